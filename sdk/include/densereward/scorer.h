// Scorer: a reward model, (instruction, history frames, current frame) -> reward in [0,1].
//
// Contract for a plugin author:
//  - history_length() frames precede the current one in every input, oldest first: those recorded
//    closest to history_stride() seconds apart before it (history.h: the one rule of training,
//    evaluation, MPC and the service; the start of an episode is padded with its first frame).
//  - cameras() names the cameras the scorer sees, in order; empty (the default) means one camera,
//    the one the caller chooses (`--camera`). With two or more, `current`/`history` hold the first
//    camera's frames and `more` the others', in the same order; a caller that lacks one of them
//    refuses to run, naming it.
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

#include "densereward/history.h"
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

// One more camera's frames of an input (see Scorer::cameras()).
struct CameraFrames {
  std::vector<ImageView> history;  // history_length() frames, oldest first
  ImageView current;
};

struct ScoreInput {
  std::string instruction;
  std::vector<ImageView> history;  // history_length() frames, oldest first
  ImageView current;
  std::vector<CameraFrames> more;  // cameras()[1], cameras()[2], ... when cameras() names them
  int frame_index = 0;             // index of the current frame in its episode
  int episode_length = 0;          // frames in the episode (MPC: its timeline if every step runs); 0 when unknown
  const PrivilegedFrame* privileged = nullptr;
};

class Scorer {
 public:
  static constexpr const char* kKind = "scorer";
  static constexpr std::uint32_t kInterfaceVersion = 2;  // 2: history_stride() in seconds, cameras()

  Scorer() = default;
  Scorer(const Scorer&) = delete;
  Scorer& operator=(const Scorer&) = delete;
  virtual ~Scorer() = default;

  [[nodiscard]] virtual int history_length() const { return 0; }
  [[nodiscard]] virtual double history_stride() const { return kDefaultHistoryStride; }  // seconds
  [[nodiscard]] virtual std::vector<std::string> cameras() const { return {}; }
  // False for a scorer that reads only `privileged` (an oracle): a caller that renders for it
  // (MPC) may skip the images.
  [[nodiscard]] virtual bool needs_images() const { return true; }
  // The square side the scorer resizes frames to (0: none, it takes them as they come): a caller
  // that renders (MPC) may render at that size and skip the resize.
  [[nodiscard]] virtual int preferred_image_size() const { return 0; }

  virtual Result<double> score(const ScoreInput& input) = 0;

  virtual std::vector<Result<double>> score_batch(std::span<const ScoreInput> inputs) {
    std::vector<Result<double>> out;
    out.reserve(inputs.size());
    for (const ScoreInput& in : inputs) out.push_back(score(in));
    return out;
  }
};

}  // namespace densereward
