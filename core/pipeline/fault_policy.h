// The fault policy of worker processes: a worker that dies (a signal, a time-out, memory) costs
// the attempt it was running, which counts as a rejection with the fault as its reason; the slot
// tries the same seed once more (a crash that does not come from the seed, such as a worker killed
// from outside, then leaves the dataset as it would have been), then moves on. Faults are counted
// per plugin and seed, in a row: the repeat of a seed that already crashed is not counted again, and
// an attempt that finishes resets the count of the plugins it used. A plugin reaching
// `max_crashes` is stopped: a mode's own plugins (its failure mode or curve, or a plugin not found
// on the stack) stop that mode, the shared ones (physics, renderer, grasp, planner) stop the run.
// Thread-safe: every worker's supervisor thread reports here.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <string>

#include "core/pipeline/worker_process.h"

namespace densereward {

class FaultPolicy {
 public:
  enum class Action { kRetry, kStopMode, kStopRun };
  struct Decision {
    Action action = Action::kRetry;
    std::string reason;  // the fault, as the rejection it counts as
    std::string text;    // for a stop: which plugin failed how often, where
  };

  FaultPolicy(int max_crashes, WorkerLimits limits) : max_crashes_(max_crashes), limits_(limits) {}

  // A worker died in an attempt of `mode` in `slot` with `seed`; `repeat`: the seed's second try.
  Decision on_fault(const WorkerFault& fault, const std::string& mode, int slot, std::uint64_t seed,
                    bool repeat = false);
  // An attempt of `mode` finished (accepted or rejected): its plugins' counts start again.
  void on_finished(const std::string& mode);

 private:
  int max_crashes_;
  WorkerLimits limits_;
  std::mutex mutex_;
  std::map<std::string, int> faults_;  // "kind:name", with "@mode" for a mode's own plugins
};

}  // namespace densereward
