// What WorldFactory reads of a pipeline config: the checked robot:, scene:, appearance:,
// cameras: and physics: sections, and the directory their relative paths start from. PipelineConfig::world()
// makes one; the scene code thus needs nothing of the config code.
#pragma once

#include <map>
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
  std::string source;    // the config file, for messages
  std::string base_dir;
  Params robot, scene;
  // Where the robot's and scene's keys given in the config came from ("robot.urdf" ->
  // "FILE:LINE:COL: "); a key the config leaves at its default has none.
  std::map<std::string, std::string> where;
  // "FILE:LINE:COL: robot.urdf" for a key given, "FILE: robot.urdf (its default)" for one left out.
  [[nodiscard]] std::string place(const std::string& key) const {
    const auto it = where.find(key);
    return it != where.end() ? it->second + key : source + ": " + key + " (its default)";
  }
  std::optional<Params> appearance;  // absent: nothing is randomised
  std::vector<Camera> cameras;
  std::optional<Params> physics;  // timestep and control_hz; absent: the defaults below stand
};

}  // namespace densereward
