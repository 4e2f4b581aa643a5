// What WorldFactory reads of a pipeline config: the checked robot:, scene:, appearance:,
// cameras: and physics: sections, and the directory their relative paths start from. PipelineConfig::world()
// makes one; the scene code thus needs nothing of the config code.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "densereward/params.h"

namespace densereward {

struct WorldConfig {
  struct Camera {
    std::string slot;  // "cameras.0", for messages
    Params keys;
  };
  std::string base_dir;
  Params robot, scene;
  std::optional<Params> appearance;  // absent: nothing is randomised
  std::vector<Camera> cameras;
  std::optional<Params> physics;  // timestep and control_hz; absent: the defaults below stand
};

}  // namespace densereward
