// RewardCurve: turns an episode's measured progress and events into per-frame reward labels.
//
// Contract for a plugin author:
//  - Input: `progress[t]` in [0,1] for every labelled frame, a phase-aware progress the core measures
//    from simulation state (it may stall or fall back, e.g. when an object drops); the episode's
//    events; and `anchors`, frames the failure mode names for the curve ("failure" for the frame of
//    the failure event, "dip_start"/"dip_end" for a recovered collision, ...) and `values`,
//    numbers the mode computed for the curve (the smooth mode's "scale").
//  - Output: exactly one label per frame, each in [0,1]. The core rounds to 3 decimals.
//  - label() is const and deterministic: no randomness, no state between calls; it may be called
//    from several threads on the same instance.
//  - A required anchor that is missing is an error value naming the anchor, never a guess.
// A failure mode names its default curve; a config can pair a mode with any other curve.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "densereward/episode.h"
#include "densereward/status.h"

namespace densereward {

struct CurveInput {
  std::span<const double> progress;
  const EventLog* events = nullptr;
  std::map<std::string, int> anchors;      // named frame indices
  std::map<std::string, double> values;    // named numbers from the mode, e.g. {"scale", 0.8}
  double frame_dt = 0.05;              // seconds between labelled frames
  bool task_completed = false;         // the object ended in the container
};

class RewardCurve {
 public:
  static constexpr const char* kKind = "reward_curve";
  static constexpr std::uint32_t kInterfaceVersion = 1;

  RewardCurve() = default;
  RewardCurve(const RewardCurve&) = delete;
  RewardCurve& operator=(const RewardCurve&) = delete;
  virtual ~RewardCurve() = default;

  [[nodiscard]] virtual Result<std::vector<double>> label(const CurveInput& input) const = 0;
};

}  // namespace densereward
