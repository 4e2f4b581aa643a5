// Scorer: a reward model, (instruction, history frames, current frame) -> reward in [0,1].
//
// Contract for a plugin author:
//  - history_length() frames precede the current one in every input, oldest first, taken every
//    frame_stride() labelled frames (the core pads the start of an episode by repeating frame 0).
//  - score() returns a value in [0,1] or an error value with a reason ("server timed out",
//    "answer 'yes' is not a number"). The evaluation counts errors and leaves them out of MAE; it
//    never turns an error into 0.
//  - score_batch() scores many independent inputs (MPC's 28 candidates, a service batch). The
//    default loops over score(); override it when the model can batch. Results keep input order.
//  - `privileged` is filled only by callers that have simulation labels (evaluation over a dataset,
//    MPC). A scorer that needs it (the oracle) returns an error when it is missing.
//  - A scorer instance is used by one thread at a time; the service makes one per worker.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "densereward/status.h"
#include "densereward/types.h"

namespace densereward {

// Simulation truth about the current frame, for oracle-like scorers.
struct PrivilegedFrame {
  double reward_label = 0.0;      // the dataset's label of this frame
  double progress = 0.0;          // measured progress of this frame
  double ee_object_distance = 0.0;
  double object_container_distance = 0.0;
  bool object_in_gripper = false;
};

struct ScoreInput {
  std::string instruction;
  std::vector<ImageView> history;  // history_length() frames, oldest first
  ImageView current;
  int frame_index = 0;             // index of the current frame in its episode
  int episode_length = 0;          // number of frames in the episode; 0 when unknown (live MPC)
  const PrivilegedFrame* privileged = nullptr;
};

class Scorer {
 public:
  static constexpr const char* kKind = "scorer";
  static constexpr std::uint32_t kInterfaceVersion = 1;

  Scorer() = default;
  Scorer(const Scorer&) = delete;
  Scorer& operator=(const Scorer&) = delete;
  virtual ~Scorer() = default;

  [[nodiscard]] virtual int history_length() const { return 0; }
  [[nodiscard]] virtual int frame_stride() const { return 1; }

  virtual Result<double> score(const ScoreInput& input) = 0;

  virtual std::vector<Result<double>> score_batch(std::span<const ScoreInput> inputs) {
    std::vector<Result<double>> out;
    out.reserve(inputs.size());
    for (const ScoreInput& in : inputs) out.push_back(score(in));
    return out;
  }
};

}  // namespace densereward
