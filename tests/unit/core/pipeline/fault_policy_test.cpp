// The fault policy of worker processes (core/pipeline/fault_policy.h): which plugin's faults stop
// a mode, which stop the run, and what a finished attempt resets.
#include "core/pipeline/fault_policy.h"

#include <gtest/gtest.h>

namespace densereward {
namespace {

WorkerFault crash(const std::string& kind, const std::string& plugin) {
  WorkerFault f;
  f.what = "SIGSEGV";
  f.plugin_kind = kind;
  f.plugin = plugin;
  f.library = plugin + ".so";
  return f;
}

TEST(FaultPolicy, AModesPluginStopsItsModeAfterMaxCrashesInARow) {
  FaultPolicy p(3, WorkerLimits{});
  const WorkerFault f = crash("failure_mode", "fault");
  EXPECT_EQ(p.on_fault(f, "fault", 0, 1).action, FaultPolicy::Action::kRetry);
  EXPECT_EQ(p.on_fault(f, "fault", 0, 2).action, FaultPolicy::Action::kRetry);
  const FaultPolicy::Decision d = p.on_fault(f, "fault", 0, 3);
  EXPECT_EQ(d.action, FaultPolicy::Action::kStopMode);
  EXPECT_NE(d.text.find("plugin 'fault' (failure_mode, fault.so) failed on 3 seeds in a row"), std::string::npos) << d.text;
  EXPECT_NE(d.reason.find("SIGSEGV"), std::string::npos) << d.reason;
}

// A seed's second try after a crash is not counted again: the limit counts seeds, so a plugin
// that crashes on one seed only is never stopped for trying it twice.
TEST(FaultPolicy, TheRepeatOfACrashedSeedIsNotCountedAgain) {
  FaultPolicy p(2, WorkerLimits{});
  const WorkerFault f = crash("failure_mode", "fault");
  EXPECT_EQ(p.on_fault(f, "fault", 0, 1).action, FaultPolicy::Action::kRetry);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(p.on_fault(f, "fault", 0, 1, true).action, FaultPolicy::Action::kRetry);
  EXPECT_EQ(p.on_fault(f, "fault", 0, 2).action, FaultPolicy::Action::kStopMode);
}

TEST(FaultPolicy, AFinishedAttemptResetsTheCountAndSharedPluginsStopTheRun) {
  FaultPolicy p(2, WorkerLimits{});
  const WorkerFault physics = crash("physics", "mujoco");
  EXPECT_EQ(p.on_fault(physics, "success", 0, 1).action, FaultPolicy::Action::kRetry);
  p.on_finished("success");  // the crashes must come in a row
  EXPECT_EQ(p.on_fault(physics, "success", 1, 2).action, FaultPolicy::Action::kRetry);
  EXPECT_EQ(p.on_fault(physics, "miss", 2, 3).action, FaultPolicy::Action::kStopRun);  // shared: counted over modes
  // A mode's own plugin is counted per mode.
  const WorkerFault curve = crash("reward_curve", "mountain");
  EXPECT_EQ(p.on_fault(curve, "collision", 3, 4).action, FaultPolicy::Action::kRetry);
  EXPECT_EQ(p.on_fault(curve, "fall", 4, 5).action, FaultPolicy::Action::kRetry);
  EXPECT_EQ(p.on_fault(curve, "fall", 5, 6).action, FaultPolicy::Action::kStopMode);
}

}  // namespace
}  // namespace densereward
