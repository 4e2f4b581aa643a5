#include "core/pipeline/fault_policy.h"

#include "densereward/failure_mode.h"
#include "densereward/reward_curve.h"

namespace densereward {

FaultPolicy::Decision FaultPolicy::on_fault(const WorkerFault& wf, const std::string& mode, int slot,
                                            std::uint64_t seed, bool repeat) {
  Decision d;
  d.reason = wf.text(limits_);
  if (repeat) return d;  // this seed's crash is counted already
  const bool of_mode = wf.plugin.empty() || wf.plugin_kind == FailureMode::kKind || wf.plugin_kind == RewardCurve::kKind;
  const std::string key = (wf.plugin.empty() ? "?" : wf.plugin_kind + ":" + wf.plugin) + (of_mode ? "@" + mode : "");
  int n = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    n = ++faults_[key];
  }
  if (n < max_crashes_) return d;
  const std::string who = wf.plugin.empty() ? "a plugin of mode '" + mode + "' (not on the stack)"
                                            : "plugin '" + wf.plugin + "' (" + wf.plugin_kind + ", " + wf.library + ")";
  d.text = who + " failed on " + std::to_string(n) + " seeds in a row, the last in episode slot " + std::to_string(slot) +
           " (seed " + std::to_string(seed) + "): " + d.reason;
  d.action = of_mode ? Action::kStopMode : Action::kStopRun;
  return d;
}

void FaultPolicy::on_finished(const std::string& mode) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = faults_.begin(); it != faults_.end();) {
    const size_t at = it->first.find('@');
    if (at == std::string::npos || it->first.compare(at + 1, std::string::npos, mode) == 0) it = faults_.erase(it);
    else ++it;
  }
}

}  // namespace densereward
