// Samples a tabletop scene from the episode's seed: a target object, a goal container and
// optional distractors at random, non-overlapping, reachable poses with random yaw, and an
// instruction from the templates. How it looks (materials, lights, cameras) is drawn after it by
// apply_appearance (appearance.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/option_table.h"
#include "core/kinematics/robot_kinematics.h"
#include "core/scene/object_library.h"
#include "densereward/params.h"
#include "densereward/renderer.h"
#include "densereward/world.h"

namespace densereward {

// The `scene:` section. The initialisers are the section's defaults; scene_params() declares the
// section's keys from them.
struct SceneOptions {
  std::string object_library = "objects/library.yaml";  // relative to the config file
  // Candidate targets (and distractors).
  std::vector<std::string> objects{"can", "cup", "lemon", "apple", "ball", "box", "bottle", "mug"};
  std::vector<std::string> containers{"bowl", "plate", "basket"};  // candidate goal containers
  int distractors = 0;
  Eigen::Vector2d table_size{1.0, 1.2};  // x, y; the top is at z = 0, the robot base at the origin
  Eigen::Vector2d table_center{0.45, 0.0};
  Eigen::Vector2d workspace_x{0.35, 0.65};
  Eigen::Vector2d workspace_y{-0.3, 0.3};
  double clearance = 0.03;  // free space between footprints
  int placement_tries = 200;
  std::vector<std::string> instruction_templates{  // "{object}", "{container}", "{prep}"
      "put the {object} {prep} the {container}", "place the {object} {prep} the {container}",
      "pick up the {object} and put it {prep} the {container}"};
};

// The section's table: its keys (types, defaults from SceneOptions{}, ranges, docs), reader and JSON.
const OptionTable<SceneOptions>& scene_table();
ParamList scene_params();
// Reads a checked `scene:` section (ConfigError for a workspace range given high to low).
SceneOptions scene_options(const Params& section);

struct SceneInstance {
  std::vector<BodySpec> bodies;  // table, floor, container, target object, distractors
  // Drawn by apply_appearance: the lights, the episode's cameras (the config's, jittered), the
  // offset on the robot's colours, and a JSON record of all it drew.
  std::vector<LightSpec> lights;
  std::vector<CameraSpec> cameras;
  Eigen::Vector3f robot_rgb_offset = Eigen::Vector3f::Zero();
  std::string appearance;
  double view_margin = 0.0;  // share of the image the object must lie inside every world camera
  std::string target;            // body name of the target object
  std::string container;         // body name of the goal container
  std::string target_kind, container_kind;  // library names
  std::string instruction;
  double table_height = 0.0;
  double object_half_height = 0.0;  // resting height of the target's origin above the table
};

// Throws ConfigError (naming the scene key) when the scene cannot be placed in
// `placement_tries` tries; `kinematics` checks that the arm reaches above each placement.
SceneInstance sample_scene(const SceneOptions& options, const ObjectLibrary& library,
                           const RobotKinematics& kinematics, std::uint64_t seed);

}  // namespace densereward
