// The learned reward model: convolutional networks over the stacked frames of each camera (the
// current one and its history, early fusion per camera) with the hashed instruction features
// joined before the head, regressing r_t in [0, 1] through a sigmoid. Two architectures:
//
// v1 (the first release's, kept as the control row): one camera, no normalisation.
//   frames [N, 3(H+1), S, S] -> conv 5x5/2 (16) -> conv 3x3/2 (32) -> conv 3x3/2 (64)
//                            -> conv 3x3/2 (128) -> flatten (128 * S/16 * S/16)
//   instruction [N, D]       -> linear (32)
//   concat -> linear (128) -> linear (1) -> sigmoid
//
// v2 (the default): a trunk per camera, batch normalisation after every convolution, a wider
// head and a training-only auxiliary head.
//   frames [N, 3(H+1)V, S, S] -> split per camera -> each: 4 x (conv 3x3/2 -> batch norm -> ReLU)
//                                with 32, 64, 128, 128 channels -> flatten
//   instruction [N, D]        -> linear (32)
//   concat -> linear (256) -> linear (1) -> sigmoid          reward (what a scorer returns)
//                          \-> linear (6 + 3)                 phase logits, distance to the object,
//                                                             object height, gripper opening:
//                                                             training targets only, never inputs
// (ReLU after every hidden layer; dropout on the image features in training.)
//
// Model files are libtorch archives holding the parameters and the input contract as metadata
// (reward_inputs.h); export_onnx writes the scoring part of the network as an ONNX graph for the
// `onnx` scorer (v2's batch normalisation folded into its convolutions).
#pragma once

#include <torch/torch.h>

#include <map>
#include <span>
#include <string>
#include <vector>

#include "reward_inputs.h"

namespace densereward::learned {

using reward_inputs::InputSpec;

inline constexpr int kAuxPhases = 6;   // Phase values (episode.h)
inline constexpr int kAuxValues = 3;   // distance, height, opening

struct RewardNetImpl : torch::nn::Module {
  // `arch`: "v1" or "v2" (std::runtime_error otherwise).
  RewardNetImpl(const InputSpec& spec, std::string arch, double dropout = 0.0);
  // The reward [N, 1].
  torch::Tensor forward(const torch::Tensor& frames, const torch::Tensor& instruction);
  // The reward [N, 1] and, for v2, the auxiliary outputs [N, kAuxPhases + kAuxValues] (undefined
  // for v1).
  std::pair<torch::Tensor, torch::Tensor> forward_all(const torch::Tensor& frames, const torch::Tensor& instruction);

  InputSpec spec;
  std::string arch;
  torch::nn::Dropout drop{nullptr};  // on the image features while training; none at inference
  // v1: c1..c4 over one camera. v2: one Sequential trunk per camera.
  torch::nn::Conv2d c1{nullptr}, c2{nullptr}, c3{nullptr}, c4{nullptr};
  std::vector<torch::nn::Sequential> trunks;
  torch::nn::Linear text{nullptr}, fc1{nullptr}, fc2{nullptr}, aux{nullptr};
};
TORCH_MODULE(RewardNet);

// "v2, history 2, stride 0.2 s, cameras exterior+wrist, size 96, text_dim 64": what a model takes;
// two models with the same text take the same inputs (fine-tuning's start model, an ensemble).
std::string describe_inputs(const std::string& arch, const InputSpec& spec);

// Throws std::runtime_error when S is not a multiple of 16 (four stride-2 layers).
void check_spec(const InputSpec& spec);

// The ranking loss over groups of candidates rolled out from one state. scores and labels are
// [G, K] (group g's K candidates). Every pair (i, j) of a group whose labels differ by more than
// `min_gap` (labels[i] > labels[j]) adds temperature * softplus((s_j - s_i) / temperature): a
// smooth hinge on the pair's order (about s_j - s_i when it is wrong, about 0 when s_i leads by
// several temperatures), weighted by the pair's label gap, so the pairs control cares about most
// count most. Averaged over the weights; 0 (still a graph of scores) when no pair qualifies.
torch::Tensor pairwise_rank_loss(const torch::Tensor& scores, const torch::Tensor& labels, double min_gap,
                                 double temperature);
// What the ranking loss orders a group's candidates by: their labels, except that with `slope` > 0
// and distances given, the candidates whose label is 0 (the reach's progress is 0 at and beyond its
// start distance, so their labels tie) are ordered by their distance to the object: the closest
// keeps 0, the others -slope x (how much farther they are). Labels above 0 are kept as they are.
std::vector<float> rank_keys(std::span<const float> labels, std::span<const float> distances, double slope);
// The pairs of [G, K] scores and labels whose labels differ by more than min_gap, and how many of
// them the scores order as the labels do (a tie in the scores counts as half).
struct OrderAgreement {
  double agree = 0;
  long pairs = 0;
};
OrderAgreement order_agreement(const torch::Tensor& scores, const torch::Tensor& labels, double min_gap);

// The archive keys besides the parameters.
constexpr const char* kFormatKey = "densereward.format";
constexpr const char* kFormat = "densereward-reward-net-2";
constexpr const char* kFormatV1 = "densereward-reward-net-1";  // files of the first release (arch v1)
constexpr const char* kArchKey = "densereward.arch";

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
