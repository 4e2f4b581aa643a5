// The mpc workflow: the paper's MPC evaluation (its Table 2 shape) for one or more scorers or
// built-in rows, every row on the same scenes and starting states (core/mpc/mpc_runner.h).
//
// It writes OUT/mpc.md (mean d_min per task with its sd over episodes, the average over the tasks
// with its standard error over the scenes, the candidates' score spread and rank correlation, the
// share scored and the time per decision; then every scene with its seed), OUT/mpc.json (the same,
// with every episode's d_min), OUT/mpc_log.csv (a line per decision) and, unless asked not to,
// OUT/videos/ (each episode with its 28 scores as bars); with `groups_file`, every decision's
// candidates for `train --groups`. A model is never steered through a scene it was trained on.
#pragma once

#include <string>
#include <vector>

#include "core/config/pipeline_config.h"
#include "core/mpc/mpc_runner.h"
#include "core/plugin_loader/plugin_registry.h"
#include "core/workflows/context.h"

namespace densereward {

struct MpcRequest {
  std::string config;                // a pipeline YAML with an mpc: section
  std::vector<std::string> scorers;  // a row each: scorer plugins, or ideal, oracle_label, oracle_distance
  std::string out_dir = "out/mpc";
  bool videos = true;
  std::string groups_file;           // non-empty: record every decision's candidates there
};

struct MpcReport {
  std::string markdown;                 // mpc.md's text
  std::vector<std::string> unmeasured;  // "scorer 'X' scored none of the N candidates (first reason: ...)"
  long groups = 0;                      // candidate groups written
};

// Throws ConfigError for bad input (no scorer, a scene a model was trained on, a camera the config
// lacks) before anything is written; RunError for what fails while running. Each episode's d_min
// goes to `log` as it finishes.
MpcReport mpc(Context& ctx, const MpcRequest& request, const Log& log = {});

// The lanes MPC rolls candidates out on, a physics backend and a renderer each, made from a
// config's physics and renderer blocks (`count` 0: one per core, at most 28), and the video's
// renderer. Sets LP_NUM_THREADS=0 unless the user chose, so that Mesa's llvmpipe rasterises in each
// lane's own thread (about 15% less time at 96 px than handing every small image to threads of its
// own); call it before any renderer is built. draw_in_lane_threads() does that alone.
void draw_in_lane_threads();
struct OwnedLanes {
  std::vector<PluginPtr<PhysicsBackend>> physics;
  std::vector<PluginPtr<Renderer>> renderers;
  std::vector<MpcLane> lanes;
  PluginPtr<Renderer> video;
};
OwnedLanes make_lanes(PluginRegistry& registry, const PipelineConfig& config, int count);

}  // namespace densereward
