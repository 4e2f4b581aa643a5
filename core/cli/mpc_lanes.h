// The lanes MPC rolls candidates out on: a physics backend and a renderer each, made from a
// config's physics and renderer blocks (the `mpc` and `bench --mpc` commands).
#pragma once

#include <algorithm>
#include <cstdlib>
#include <thread>
#include <vector>

#include "core/config/pipeline_config.h"
#include "core/mpc/mpc_runner.h"
#include "core/plugin_loader/plugin_registry.h"

namespace densereward::cli {

struct OwnedLanes {
  std::vector<PluginPtr<PhysicsBackend>> physics;
  std::vector<PluginPtr<Renderer>> renderers;
  std::vector<MpcLane> lanes;
  PluginPtr<Renderer> video;  // the video camera's (MpcRunner's `video`)
};

// Each lane draws in a thread of its own, so Mesa's llvmpipe rasterises best in the calling
// thread (LP_NUM_THREADS=0) rather than handing every small image to threads of its own; at 96 px
// that drew in about 15% less time. Unless the user chose; read when the first renderer opens
// the display, so call it before any renderer is built.
inline void draw_in_lane_threads() { ::setenv("LP_NUM_THREADS", "0", 0); }

// `count` lanes (0: one per core, at most 28: one per candidate), and the video renderer.
inline OwnedLanes make_lanes(PluginRegistry& registry, const PipelineConfig& cfg, int count) {
  if (count <= 0) count = static_cast<int>(std::thread::hardware_concurrency());
  count = std::clamp(count, 1, 28);
  draw_in_lane_threads();
  const ConfigBlock& pb = cfg.require("physics");
  const ConfigBlock& rb = cfg.require("renderer");
  OwnedLanes out;
  out.video = registry.create<Renderer>(*rb.factory, rb.params);
  for (int k = 0; k < count; ++k) {
    out.physics.push_back(registry.create<PhysicsBackend>(*pb.factory, pb.params));
    out.renderers.push_back(registry.create<Renderer>(*rb.factory, rb.params));
    out.lanes.push_back({out.physics.back().get(), out.renderers.back().get()});
  }
  return out;
}

}  // namespace densereward::cli
