// The learned reward model: a small convolutional network over the stacked frames (the current one
// and its history, early fusion) with the hashed instruction features joined before the head,
// regressing r_t in [0, 1] through a sigmoid. Sized for CPUs: about 0.4 M parameters and 7 M
// multiply-adds per frame at 64 x 64 with H = 2.
//
//   frames [N, 3(H+1), S, S] -> conv 5x5/2 (16) -> conv 3x3/2 (32) -> conv 3x3/2 (64)
//                            -> conv 3x3/2 (128) -> flatten (128 * S/16 * S/16)
//   instruction [N, D]       -> linear (32)
//   concat -> linear (128) -> linear (1) -> sigmoid         (ReLU after every hidden layer;
//                                                           dropout on the image features in training)
//
// Model files are libtorch archives holding the parameters and the input contract as metadata
// (reward_inputs.h); export_onnx writes the same network as an ONNX graph for the `onnx` scorer.
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>

#include "reward_inputs.h"

namespace densereward::learned {

using reward_inputs::InputSpec;

struct RewardNetImpl : torch::nn::Module {
  explicit RewardNetImpl(const InputSpec& spec, double dropout = 0.0);
  torch::Tensor forward(const torch::Tensor& frames, const torch::Tensor& instruction);

  InputSpec spec;
  torch::nn::Dropout drop{nullptr};  // on the image features while training; none at inference
  torch::nn::Conv2d c1{nullptr}, c2{nullptr}, c3{nullptr}, c4{nullptr};
  torch::nn::Linear text{nullptr}, fc1{nullptr}, fc2{nullptr};
};
TORCH_MODULE(RewardNet);

// Throws std::runtime_error when S is not a multiple of 16 (four stride-2 layers).
void check_spec(const InputSpec& spec);

// The archive keys besides the parameters.
constexpr const char* kFormatKey = "densereward.format";
constexpr const char* kFormat = "densereward-reward-net-1";

// Writes the network and its metadata (plus `extra` string entries) to `archive`.
void write_model(torch::serialize::OutputArchive& archive, RewardNet& net,
                 const std::map<std::string, std::string>& extra = {});
// Reads a model file written by save_model or a trainer checkpoint. Throws std::runtime_error
// naming the file for a missing, truncated or foreign file and for parameters whose shapes do not
// match the architecture its metadata describes.
RewardNet load_model(const std::string& path);
RewardNet read_model(torch::serialize::InputArchive& archive, const std::string& where);
// A model file's bytes (what save_model writes), e.g. to keep the best epoch's model in memory.
std::string model_bytes(RewardNet& net);
void save_model(const std::string& path, RewardNet& net);
// Writes `bytes` to `path` through `path`.tmp and a rename, so a reader never sees half a file and
// a failed write leaves an earlier file as it was. Throws std::runtime_error naming the file.
void write_file(const std::string& path, const std::string& bytes);
// String entries of an archive (metadata); missing keys are absent from the map.
std::map<std::string, std::string> read_strings(torch::serialize::InputArchive& archive,
                                                const std::vector<std::string>& keys);

// The network as an ONNX graph (opset 11; inputs "frames" and "instruction", output "reward",
// batch dimension free), its metadata in the model's metadata_props. Checked with ONNX's checker.
void export_onnx(RewardNet& net, const std::string& out_path);

}  // namespace densereward::learned
