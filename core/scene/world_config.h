// What WorldFactory reads of a pipeline config: the checked robot:, scene:, appearance:,
// cameras: and physics: sections, and the directory their relative paths start from. PipelineConfig::world()
// makes one; the scene code thus needs nothing of the config code.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/common/option_table.h"
#include "densereward/params.h"
#include "densereward/types.h"

namespace densereward {

// The robot: section as the config gives it (WorldFactory turns it into RobotOptions).
struct RobotSection {
  std::string urdf = "robots/panda.urdf";  // relative to the config file
  std::string mjcf;                        // instead of urdf: an MJCF robot (core/robot/mjcf_robot.h)
  std::string gripper_mjcf;                // with mjcf: the gripper's own file, fixed to gripper_attach
  std::string gripper_attach;
  std::string ee_link = "panda_tcp";
  std::vector<std::string> arm_joints;     // empty: every moving joint from base to ee_link
  std::vector<std::string> finger_joints{"panda_finger_joint1"};
  std::vector<double> home{0, -kPi / 4, 0, -3 * kPi / 4, 0, kPi / 2, kPi / 4};  // the maker's "ready" pose
  Vec3 base_position = Vec3::Zero();
  double base_yaw = 0.0;
  static constexpr double kPi = 3.14159265358979323846;
};

// One entry of the cameras: list.
struct CameraSection {
  std::string name = "camera";
  int width = 224, height = 224;
  double fovy = 45.0;
  std::string mount = "world";
  Vec3 position{1.2, 0.0, 0.6}, target{0.45, 0.0, 0.05}, up{0, 0, 1};
};

// The physics: block's keys besides its plugin.
struct PhysicsSection {
  double timestep = 0.002;
  double control_hz = 100.0;
};

// Their tables (core/common/option_table.h; defined beside their reader, world_factory.cpp).
const OptionTable<RobotSection>& robot_table();
const OptionTable<CameraSection>& camera_table();
const OptionTable<PhysicsSection>& physics_table();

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
