// The `onnx` scorer: runs a reward model trained anywhere (PyTorch, or exported by
// `densereward export onnx`) with OpenCV's DNN module, on the inputs of reward_inputs.h.
//
// The model needs a 4-D input "frames" [N, 3(H+1)V, S, S] and a 2-D input "instruction" [N, D]
// (any names: the first 4-D and the first 2-D input), and one output holding the reward. S and D
// come from the input shapes; the V cameras, the stride between history frames (seconds) and so H
// from the metadata entries that `densereward export onnx` writes ("densereward.cameras",
// "densereward.history_stride_s"), else from the `cameras` and `history_stride` keys (one camera,
// 0.2 s when neither says). The graph is read once with ONNX's protobuf classes for those shapes
// and metadata, then handed to OpenCV. With `ensemble`, more such files of the same inputs score
// beside it and the score is the mean of their rewards, as the `learned` scorer's ensemble.
#include <onnx/onnx_pb.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>
#include <opencv2/dnn.hpp>

#include "densereward/plugin.h"
#include "densereward/scorer.h"
#include "reward_inputs.h"

namespace {

using namespace densereward;
namespace fs = std::filesystem;

struct GraphInputs {
  std::string frames, instruction;
  std::string for_opencv;  // the model with every free input dimension set to 1
  reward_inputs::InputSpec spec;
  int channels = 0;
  std::map<std::string, std::string> metadata;
};

std::int64_t dim(const onnx::TensorShapeProto& shape, int i) {
  const auto& d = shape.dim(i);
  return d.has_dim_value() ? d.dim_value() : -1;
}

GraphInputs read_graph(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw std::invalid_argument(path + ": model file does not exist");
  std::ifstream in(path, std::ios::binary);
  onnx::ModelProto model;
  if (!in || !model.ParseFromIstream(&in))
    throw std::invalid_argument(path + ": not an ONNX model (the protobuf does not parse: truncated or another format)");
  if (!model.has_graph() || model.graph().node_size() == 0)
    throw std::invalid_argument(path + ": the ONNX model has no graph");
  GraphInputs g;
  for (const auto& p : model.metadata_props()) g.metadata[p.key()] = p.value();
  std::set<std::string> initialisers;
  for (const auto& t : model.graph().initializer()) initialisers.insert(t.name());
  std::string seen;
  for (const auto& input : model.graph().input()) {
    if (initialisers.count(input.name())) continue;  // older exporters list weights as inputs
    const auto& shape = input.type().tensor_type().shape();
    seen += (seen.empty() ? "" : ", ") + input.name() + " (" + std::to_string(shape.dim_size()) + "-D)";
    if (shape.dim_size() == 4 && g.frames.empty()) {
      const std::int64_t c = dim(shape, 1), h = dim(shape, 2), w = dim(shape, 3);
      if (c <= 0 || c % 3 != 0 || h <= 0 || h != w)
        throw std::invalid_argument(path + ": input '" + input.name() + "' has shape [N, " + std::to_string(c) + ", " +
                                    std::to_string(h) + ", " + std::to_string(w) +
                                    "]; a reward model takes [N, 3(H+1), S, S] with fixed C and S");
      g.frames = input.name();
      g.channels = static_cast<int>(c);
      g.spec.size = static_cast<int>(h);
    } else if (shape.dim_size() == 2 && g.instruction.empty()) {
      if (dim(shape, 1) <= 0)
        throw std::invalid_argument(path + ": input '" + input.name() + "' needs a fixed feature size [N, D]");
      g.instruction = input.name();
      g.spec.text_dim = static_cast<int>(dim(shape, 1));
    }
  }
  // OpenCV 4.6's importer infers shapes from the declared input shapes and fails on a free
  // (named) batch dimension, in Concat at import and in Flatten at run time; the batch given to
  // setInput() replaces the declared one anyway, so the model it gets declares 1.
  for (auto& input : *model.mutable_graph()->mutable_input())
    for (auto& d : *input.mutable_type()->mutable_tensor_type()->mutable_shape()->mutable_dim())
      if (!d.has_dim_value()) d.set_dim_value(1);
  g.for_opencv = model.SerializeAsString();
  if (g.frames.empty() || g.instruction.empty())
    throw std::invalid_argument(path + ": a reward model needs a 4-D frames input and a 2-D instruction input; it has: " +
                                (seen.empty() ? std::string("none") : seen));
  return g;
}

// One loaded graph: OpenCV's net and the names of its two inputs.
struct OnnxModel {
  cv::dnn::Net net;
  std::string frames, text;
};

class OnnxScorer final : public Scorer {
 public:
  using Interface = Scorer;
  static constexpr const char* kName = "onnx";
  static constexpr const char* kDoc = "a reward model in ONNX format, run with OpenCV's DNN module";
  static ParamList declare_params() {
    return {param_string("model", "", "the .onnx file"),
            param_strings("ensemble", {},
                          "more .onnx files of the same inputs as `model`: the score is the mean of all their "
                          "rewards (each costs a forward pass)"),
            param_int("history", -1, -1, 16, "history frames the model must take (-1: whatever its input shape says)"),
            param_double("history_stride", -1.0, -1.0, 60.0,
                         "seconds between history frames (-1: the model's metadata, else 0.2)"),
            param_strings("cameras", {}, "cameras the model sees, in order (empty: its metadata, else one)"),
            param_int("batch", 64, 1, 4096, "frames per forward pass in a batch call")};
  }

  explicit OnnxScorer(const Params& p) : batch_(static_cast<int>(p.get_int("batch"))) {
    const std::string path = reward_inputs::model_path(p, "an .onnx file");
    models_.push_back(load(p, path, &spec_));
    const int wanted = static_cast<int>(p.get_int("history"));
    if (wanted >= 0 && wanted != spec_.history)
      throw std::invalid_argument("scorer.history is " + std::to_string(wanted) + " but " + path + " takes " +
                                  std::to_string(spec_.history) + " history frames (its input has " +
                                  std::to_string(spec_.channels()) + " channels)");
    const std::string want = spec_.describe_inputs();
    for (const std::string& name : p.get_strings("ensemble")) {
      const std::string file = reward_inputs::config_relative(p, name);
      reward_inputs::InputSpec member;
      models_.push_back(load(p, file, &member));
      if (member.describe_inputs() != want)
        throw std::invalid_argument("scorer.ensemble: " + file + " takes " + member.describe_inputs() + "; " + path +
                                    " (scorer.model) takes " + want);
    }
  }

  [[nodiscard]] int history_length() const override { return spec_.history; }
  [[nodiscard]] double history_stride() const override { return spec_.stride; }
  [[nodiscard]] int preferred_image_size() const override { return spec_.size; }
  [[nodiscard]] std::vector<std::string> cameras() const override { return spec_.cameras; }

  Result<double> score(const ScoreInput& input) override { return score_batch({&input, 1}).front(); }

  std::vector<Result<double>> score_batch(std::span<const ScoreInput> inputs) override {
    return reward_inputs::score_in_batches(inputs, spec_, batch_, [&](std::vector<float>& frames, std::vector<float>& text, int n) {
      const int fshape[] = {n, spec_.channels(), spec_.size, spec_.size};
      const int tshape[] = {n, spec_.text_dim};
      std::vector<float> sum(static_cast<size_t>(n), 0.0f);
      for (OnnxModel& m : models_) {
        cv::Mat r;
        try {
          m.net.setInput(cv::Mat(4, fshape, CV_32F, frames.data()), m.frames);
          m.net.setInput(cv::Mat(2, tshape, CV_32F, text.data()), m.text);
          r = m.net.forward();
        } catch (const cv::Exception& ex) {
          throw std::runtime_error("OpenCV DNN: " + ex.err);
        }
        if (r.total() != static_cast<size_t>(n))
          throw std::runtime_error("the model gave " + std::to_string(r.total()) + " rewards for " + std::to_string(n) +
                                   " inputs");
        for (int i = 0; i < n; ++i) sum[static_cast<size_t>(i)] += r.ptr<float>()[i];
      }
      if (models_.size() > 1)
        for (float& v : sum) v /= static_cast<float>(models_.size());
      return sum;
    });
  }

 private:
  // Loads `path` and fills `spec` from its input shapes and metadata (or the scorer's keys).
  static OnnxModel load(const Params& p, const std::string& path, reward_inputs::InputSpec* spec) {
    GraphInputs g = read_graph(path);
    *spec = g.spec;
    // Cameras and stride from the metadata when the exporter wrote them, else from the keys.
    if (g.metadata.count("densereward.history")) {
      const reward_inputs::InputSpec meta = reward_inputs::from_metadata(g.metadata, path);
      spec->stride = meta.stride;
      spec->cameras = meta.cameras;
      reward_inputs::check_scorer_keys(p, *spec, path);
    } else {
      const double stride = p.get_double("history_stride");
      spec->stride = stride > 0 ? stride : kDefaultHistoryStride;
      spec->cameras = p.get_strings("cameras");
    }
    if (g.channels % (3 * spec->views()) != 0)
      throw std::invalid_argument(path + ": its frames input has " + std::to_string(g.channels) + " channels, not 3(H+1) for each of " +
                                  std::to_string(spec->views()) + " cameras");
    spec->history = g.channels / (3 * spec->views()) - 1;
    OnnxModel m;
    m.frames = g.frames;
    m.text = g.instruction;
    try {
      m.net = cv::dnn::readNetFromONNX(g.for_opencv.data(), g.for_opencv.size());
    } catch (const cv::Exception& e) {
      throw std::invalid_argument(path + ": OpenCV's DNN module cannot load it: " + e.err);
    }
    m.net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    m.net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    return m;
  }

  reward_inputs::InputSpec spec_;
  int batch_;
  std::vector<OnnxModel> models_;  // scorer.model, then scorer.ensemble's
};

}  // namespace

DENSEREWARD_PLUGIN("onnx", "0.1.0", OnnxScorer)
