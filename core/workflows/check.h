// The check workflow: a pipeline config validated as `generate` would use it, before any attempt:
// every key (the loader), every plugin created once (what only a constructor can judge), and the
// world built (the robot's URDF, meshes, joints and home pose, the object library, the cameras).
#pragma once

#include <string>
#include <vector>

#include "core/workflows/context.h"

namespace densereward {

struct ConfigCheck {
  int plugin_blocks = 0;
  std::string digest;
  std::vector<std::string> warnings;  // the object library's; the rl section's reward (rl_reward_warnings)
};

// Throws ConfigError naming the file, the block or the key.
ConfigCheck check_config(Context& ctx, const std::string& file);

}  // namespace densereward
