// The inputs of an image reward model, shared by the model formats so that a model trained here
// and exported, or trained elsewhere to the same contract, sees exactly the same numbers:
//
//   frames       float32 [N, 3 * (H + 1) * V, S, S]: for each of the V cameras in turn, its H
//                history frames (oldest first; history by time, densereward/history.h) then its
//                current frame, each resized to S x S by pixel-area averaging, RGB planes with
//                values v / 255 - 0.5. V = 1 when the model names no cameras (the caller's one).
//   instruction  float32 [N, D]: the instruction's words (lower case, split at anything that is
//                not a letter or digit) hashed into D bins (FNV-1a 32-bit, modulo D), counts
//                scaled to unit length. A hashed bag of words is enough here: the templates differ
//                only in the object and container named.
//   output       [N, 1], the reward in [0, 1].
//
// The model files carry these numbers as metadata (keys below), so a scorer knows H, the stride
// between history frames (seconds), the cameras, S and D without being told.
#pragma once

#include <functional>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "densereward/params.h"
#include "densereward/scorer.h"
#include "densereward/types.h"

namespace densereward::reward_inputs {

struct InputSpec {
  int history = 2;                   // H
  double stride = kDefaultHistoryStride;  // seconds between history frames
  int size = 64;                     // S
  int text_dim = 64;                 // D
  std::vector<std::string> cameras;  // the V cameras in order; empty: one, the caller's
  [[nodiscard]] int views() const { return cameras.empty() ? 1 : static_cast<int>(cameras.size()); }
  [[nodiscard]] int channels_per_view() const { return 3 * (history + 1); }
  [[nodiscard]] int channels() const { return channels_per_view() * views(); }
  [[nodiscard]] long frame_floats() const { return static_cast<long>(channels()) * size * size; }
  // "history 2, stride 0.2 s, cameras exterior+wrist, size 96": for messages.
  [[nodiscard]] std::string describe() const;
  // describe() and ", text_dim 64": all a model takes; two models with the same text take the same
  // inputs (an ensemble's members, fine-tuning's start model).
  [[nodiscard]] std::string describe_inputs() const;
};

// Metadata as key/value strings ("densereward.history" = "2", ...) and back. from_metadata throws
// std::runtime_error naming the missing or malformed key; `where` names the model file. Models
// written before strides were seconds carry "densereward.stride" in frames: read as 20 Hz frames
// (0.05 s each), the only frame rate datasets had then.
std::map<std::string, std::string> to_metadata(const InputSpec& spec);
InputSpec from_metadata(const std::map<std::string, std::string>& meta, const std::string& where);
// Every metadata key from_metadata reads (the legacy one included).
std::vector<std::string> metadata_keys();

// The scorer's `history_stride` and `cameras` keys against the model's: -1 / empty take the
// model's; anything else must equal it. Throws std::invalid_argument naming the key, the model
// file and both values.
void check_scorer_keys(const Params& params, const InputSpec& model, const std::string& where);

// The scorer's `model` key, resolved against the directory of the config it came from. Throws
// std::invalid_argument when it is empty (`what` says which file the scorer takes).
std::string model_path(const Params& params, const std::string& what);
// A file named in `params`, resolved like `model`: against the directory of the config it came
// from, unless absolute.
std::string config_relative(const Params& params, const std::string& path);

// One frame resized to S x S, as 8-bit RGB (S * S * 3, row-major): what the trainer keeps.
std::vector<std::uint8_t> resize_frame(const ImageView& frame, int size);
// Writes the 3 planes of one resized frame (S * S * 3 bytes) as floats into `out` (3 * S * S).
void planes_from_resized(const std::uint8_t* resized, int size, float* out);
// The whole frame stack of one input (history then current) into `out` (spec.frame_floats()).
// Fails when the input's history is not spec.history frames long or a frame is not RGB.
Status stack_frames(const ScoreInput& input, const InputSpec& spec, float* out);

std::vector<float> instruction_features(const std::string& instruction, int dim);

// Scores `inputs` in chunks of `batch`: stacks each chunk's valid inputs into `frames`
// (n * spec.frame_floats()) and `text` (n * spec.text_dim) and calls run(frames, text, n), which
// returns n rewards or throws std::exception. An input that cannot be stacked, or a chunk whose
// run throws, gets an error with the reason; results keep input order.
using BatchRun = std::function<std::vector<float>(std::vector<float>& frames, std::vector<float>& text, int n)>;
std::vector<Result<double>> score_in_batches(std::span<const ScoreInput> inputs, const InputSpec& spec, int batch,
                                             const BatchRun& run);

}  // namespace densereward::reward_inputs
