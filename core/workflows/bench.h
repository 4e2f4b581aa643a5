// The bench workflow: one run that measures, side by side, the engine's stepping and the renderer
// alone, the whole pipeline per mode against the physics steps and renders its episodes needed,
// and `generate` with 1..N workers (scaling and peak memory). Each pipeline figure comes from a
// child `densereward generate` process (Context::worker_executable), so its peak memory is its
// own; the engine and renderer figures come from this process, on the scenes of seeds 1-8. With
// `mpc`: MPC's decision steps for the inputs scorers ask for, on 1..N lanes; with `rl_steps`: the
// RL environment's steps per second; with `library_episodes`: the library sweep (success episodes
// of every object, acceptance per object); with `label_demos`: labelling others' demonstrations
// against generating, on one core each. Each writes its tables (.md, .json) to `out_dir`.
#pragma once

#include <string>
#include <vector>

#include "core/workflows/context.h"

namespace densereward {

struct BenchOptions {
  int episodes_per_mode = 2;
  std::vector<int> workers{1, 2};
  int steps = 5000;   // physics steps timed alone
  int renders = 200;  // images timed alone
  bool previews = false;
  bool pin = true;  // run N workers on N cores (sched_setaffinity)
  std::string out_dir = "out/bench";
  bool mpc = false;    // time MPC decision steps (CONFIG has an mpc: section) instead of generation
  int mpc_steps = 5;   // decision steps timed per input and lane count
  int rl_steps = 0;    // > 0: time this many RL environment steps (CONFIG has an rl: section) instead
  bool alone_only = false;   // time the engine and the renderer alone; no pipeline runs
  int library_episodes = 0;  // > 0: the library sweep, this many success episodes of every object
  // Not empty: `label` of this demonstration file (with label_config's cameras) against `generate`
  // of CONFIG (episodes_per_mode per mode), one worker each, frames and images per second.
  std::string label_demos;
  std::string label_config;  // default: the shipped configs/label_robosuite.yaml
  std::vector<std::string> label_assets;  // the label run's --assets
};

struct BenchReport {
  std::string text;   // the tables and the files written, for the front to print
  int status = 0;     // 1 when the sweep measured nothing (no object gave an episode)
  std::string error;  // why, when status is 1
};

// Progress lines go to `log`. Throws ConfigError / RunError.
BenchReport bench(Context& ctx, const std::string& file, const BenchOptions& options, const Log& log = {});

}  // namespace densereward
