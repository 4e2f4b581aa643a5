#include "reward_inputs.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "densereward/number_text.h"

namespace densereward::reward_inputs {
namespace {

constexpr const char* kHistory = "densereward.history";
constexpr const char* kStride = "densereward.history_stride_s";
constexpr const char* kLegacyStride = "densereward.stride";  // frames, before strides were seconds
constexpr const char* kSize = "densereward.size";
constexpr const char* kTextDim = "densereward.text_dim";
constexpr const char* kCameras = "densereward.cameras";
constexpr double kLegacyFrameDt = 0.05;

std::string joined(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

int read_int(const std::map<std::string, std::string>& meta, const char* key, int lo, int hi,
             const std::string& where) {
  auto it = meta.find(key);
  if (it == meta.end())
    throw std::runtime_error(where + ": no metadata '" + key +
                             "'; it is not a DenseReward reward model (see plugins/common/reward_inputs/reward_inputs.h)");
  size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(it->second, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != it->second.size() || v < lo || v > hi)
    throw std::runtime_error(where + ": metadata '" + key + "' is '" + it->second + "', expected an integer in [" +
                             std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

}  // namespace

std::string InputSpec::describe() const {
  char stride_text[32];
  std::snprintf(stride_text, sizeof(stride_text), "%g", stride);
  return "history " + std::to_string(history) + ", stride " + stride_text + " s, cameras " +
         (cameras.empty() ? std::string("(the caller's one)") : joined(cameras, "+")) + ", size " +
         std::to_string(size);
}

std::string InputSpec::describe_inputs() const { return describe() + ", text_dim " + std::to_string(text_dim); }

std::map<std::string, std::string> to_metadata(const InputSpec& s) {
  std::map<std::string, std::string> m;
  m[kHistory] = std::to_string(s.history);
  char stride_text[32];
  const auto end = std::to_chars(stride_text, stride_text + sizeof(stride_text), s.stride).ptr;  // shortest exact
  m[kStride] = std::string(stride_text, end);
  m[kSize] = std::to_string(s.size);
  m[kTextDim] = std::to_string(s.text_dim);
  m[kCameras] = joined(s.cameras, ",");
  return m;
}

std::vector<std::string> metadata_keys() { return {kHistory, kStride, kLegacyStride, kSize, kTextDim, kCameras}; }

InputSpec from_metadata(const std::map<std::string, std::string>& meta, const std::string& where) {
  InputSpec s;
  s.history = read_int(meta, kHistory, 0, 16, where);
  if (auto it = meta.find(kStride); it != meta.end()) {
    char* end = nullptr;
    s.stride = std::strtod(it->second.c_str(), &end);
    if (end == it->second.c_str() || *end != '\0' || !(s.stride > 0) || s.stride > 60)
      throw std::runtime_error(where + ": metadata '" + kStride + "' is '" + it->second +
                               "', expected seconds in (0, 60]");
  } else {
    s.stride = read_int(meta, kLegacyStride, 1, 10000, where) * kLegacyFrameDt;
  }
  s.size = read_int(meta, kSize, 8, 1024, where);
  s.text_dim = read_int(meta, kTextDim, 1, 65536, where);
  if (auto it = meta.find(kCameras); it != meta.end() && !it->second.empty()) {
    std::string item;
    for (char c : it->second + ",") {
      if (c != ',') {
        item += c;
        continue;
      }
      if (item.empty()) throw std::runtime_error(where + ": metadata '" + kCameras + "' has an empty camera name");
      s.cameras.push_back(item);
      item.clear();
    }
  }
  return s;
}

void check_scorer_keys(const Params& p, const InputSpec& model, const std::string& where) {
  const double stride = p.get_double("history_stride");
  if (stride >= 0 && std::abs(stride - model.stride) > 1e-9)
    throw std::invalid_argument("scorer.history_stride is " + number_text(stride) + " s but " + where +
                                " was trained with " + number_text(model.stride) +
                                " s between history frames (leave it at -1 to take the model's)");
  const std::vector<std::string> cams = p.get_strings("cameras");
  if (!cams.empty() && cams != model.cameras)
    throw std::invalid_argument("scorer.cameras is [" + joined(cams, ", ") + "] but " + where + " was trained on [" +
                                (model.cameras.empty() ? std::string("one camera") : joined(model.cameras, ", ")) +
                                "] (leave it empty to take the model's)");
}

std::string model_path(const Params& params, const std::string& what) {
  const std::string& path = params.get_string("model");
  if (path.empty()) throw std::invalid_argument("scorer.model: this scorer needs " + what);
  return config_relative(params, path);
}

std::string config_relative(const Params& params, const std::string& path) {
  if (params.base_dir.empty() || std::filesystem::path(path).is_absolute()) return path;
  return (std::filesystem::path(params.base_dir) / path).lexically_normal().string();
}

std::vector<std::uint8_t> resize_frame(const ImageView& frame, int size) {
  std::vector<std::uint8_t> out(static_cast<size_t>(size) * size * 3);
  const cv::Mat src(frame.height, frame.width, CV_8UC3, const_cast<std::uint8_t*>(frame.data), frame.stride());
  cv::Mat dst(size, size, CV_8UC3, out.data());
  cv::resize(src, dst, dst.size(), 0, 0, cv::INTER_AREA);
  return out;
}

void planes_from_resized(const std::uint8_t* px, int size, float* out) {
  const long n = static_cast<long>(size) * size;
  for (long i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) out[c * n + i] = static_cast<float>(px[i * 3 + c]) / 255.0f - 0.5f;
}

Status stack_frames(const ScoreInput& input, const InputSpec& spec, float* out) {
  if (static_cast<int>(input.more.size()) + 1 < spec.views())
    return Status::error("the model sees " + std::to_string(spec.views()) + " cameras (" + joined(spec.cameras, ", ") +
                         "), the input has " + std::to_string(input.more.size() + 1));
  const long per = 3L * spec.size * spec.size;
  for (int v = 0; v < spec.views(); ++v) {
    const std::vector<ImageView>& history = v == 0 ? input.history : input.more[static_cast<size_t>(v - 1)].history;
    const ImageView& current = v == 0 ? input.current : input.more[static_cast<size_t>(v - 1)].current;
    if (static_cast<int>(history.size()) != spec.history)
      return Status::error("the model takes " + std::to_string(spec.history) + " history frames, the input has " +
                           std::to_string(history.size()));
    for (int k = 0; k <= spec.history; ++k) {
      const ImageView& f = k < spec.history ? history[static_cast<size_t>(k)] : current;
      if (f.empty() || f.channels != 3)
        return Status::error("frame " + std::to_string(k) + " of the input is " +
                             (f.empty() ? std::string("empty") : std::to_string(f.channels) + "-channel") +
                             "; the model takes RGB frames");
      planes_from_resized(resize_frame(f, spec.size).data(), spec.size,
                          out + (static_cast<long>(v) * (spec.history + 1) + k) * per);
    }
  }
  return Status::ok();
}

std::vector<float> instruction_features(const std::string& text, int dim) {
  std::vector<float> v(static_cast<size_t>(dim), 0.0f);
  std::uint32_t h = 2166136261u;
  bool in_word = false;
  auto finish = [&] {
    if (in_word) v[h % static_cast<std::uint32_t>(dim)] += 1.0f;
    h = 2166136261u;
    in_word = false;
  };
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c)) {
      h = (h ^ static_cast<std::uint32_t>(std::tolower(c))) * 16777619u;
      in_word = true;
    } else {
      finish();
    }
  }
  finish();
  double norm = 0;
  for (float x : v) norm += static_cast<double>(x) * x;
  if (norm > 0)
    for (float& x : v) x = static_cast<float>(x / std::sqrt(norm));
  return v;
}

std::vector<Result<double>> score_in_batches(std::span<const ScoreInput> inputs, const InputSpec& spec, int batch,
                                             const BatchRun& run) {
  std::vector<double> value(inputs.size(), 0.0);
  std::vector<std::string> error(inputs.size());
  std::map<std::string, std::vector<float>> text_of;  // instruction features, once per instruction
  for (size_t b = 0; b < inputs.size(); b += static_cast<size_t>(batch)) {
    const size_t e = std::min(inputs.size(), b + static_cast<size_t>(batch));
    std::vector<float> frames(static_cast<size_t>(spec.frame_floats()) * (e - b));
    std::vector<float> text(static_cast<size_t>(spec.text_dim) * (e - b));
    std::vector<size_t> rows;  // the inputs stacked, in row order
    for (size_t i = b; i < e; ++i) {
      const Status s = stack_frames(inputs[i], spec, frames.data() + rows.size() * spec.frame_floats());
      if (!s) {
        error[i] = s.message();
        continue;
      }
      auto it = text_of.find(inputs[i].instruction);
      if (it == text_of.end())
        it = text_of.emplace(inputs[i].instruction, instruction_features(inputs[i].instruction, spec.text_dim)).first;
      std::copy(it->second.begin(), it->second.end(), text.begin() + static_cast<long>(rows.size()) * spec.text_dim);
      rows.push_back(i);
    }
    if (rows.empty()) continue;
    const int n = static_cast<int>(rows.size());
    frames.resize(static_cast<size_t>(spec.frame_floats()) * rows.size());
    text.resize(static_cast<size_t>(spec.text_dim) * rows.size());
    try {
      const std::vector<float> r = run(frames, text, n);
      if (static_cast<int>(r.size()) != n)
        throw std::runtime_error("the model returned " + std::to_string(r.size()) + " values for " + std::to_string(n) +
                                 " inputs; a reward model returns one per input");
      for (int k = 0; k < n; ++k) value[rows[static_cast<size_t>(k)]] = static_cast<double>(r[static_cast<size_t>(k)]);
    } catch (const std::exception& ex) {
      for (size_t i : rows) error[i] = ex.what();
    }
  }
  std::vector<Result<double>> out;
  out.reserve(inputs.size());
  for (size_t i = 0; i < inputs.size(); ++i)
    out.push_back(error[i].empty() ? Result<double>(value[i]) : Result<double>(Status::error(error[i])));
  return out;
}

}  // namespace densereward::reward_inputs
