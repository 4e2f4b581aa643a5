// Turns the world sections of a checked pipeline config (WorldConfig: PipelineConfig::world())
// into worlds: loads the robot and the object library once, then makes the WorldSpec of any
// episode seed (robot + sampled scene + lights + physics step) and the camera specs every
// renderer gets.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/kinematics/robot_kinematics.h"
#include "core/scene/appearance.h"
#include "core/scene/object_library.h"
#include "core/scene/scene_sampler.h"
#include "core/scene/world_config.h"
#include "densereward/grasp_sampler.h"
#include "densereward/renderer.h"
#include "densereward/world.h"

namespace densereward {

// The cameras: section read and checked against `robot` (a mounted camera names one of its links).
// Throws ConfigError naming the camera's slot and key.
std::vector<CameraSpec> camera_specs(const WorldConfig& config, const RobotSpec& robot);

class WorldFactory {
 public:
  // Throws ConfigError for a bad robot, library or camera section.
  explicit WorldFactory(const WorldConfig& config);
  // The config's physics, cameras and appearance for a robot read elsewhere (an imported
  // demonstration's); no object library is loaded, so it draws no scenes (make() throws): it
  // serves episodes begun from a given state (core/episode/episode_start.h).
  WorldFactory(const WorldConfig& config, RobotSpec robot);

  // The world of one episode; `scene` receives what was sampled and drawn (its cameras included:
  // every renderer of the episode takes scene.cameras, not cameras()).
  [[nodiscard]] WorldSpec make(std::uint64_t seed, SceneInstance& scene) const;
  // The same with the target object and the container fixed (MPC tasks).
  [[nodiscard]] WorldSpec make_for(std::uint64_t seed, const std::string& object, const std::string& container,
                                   SceneInstance& scene) const;

  [[nodiscard]] const RobotSpec& robot() const { return robot_; }
  [[nodiscard]] const RobotKinematics& kinematics() const { return *kinematics_; }
  // The gripper's opening and finger pads, measured from the robot (body_extent.h).
  [[nodiscard]] const GripperGeometry& gripper() const { return gripper_; }
  [[nodiscard]] const ObjectLibrary& library() const { return library_; }
  // The cameras as configured (before the appearance's jitter).
  [[nodiscard]] const std::vector<CameraSpec>& cameras() const { return cameras_; }
  [[nodiscard]] const AppearanceOptions& appearance() const { return appearance_; }
  [[nodiscard]] double timestep() const { return timestep_; }
  [[nodiscard]] int steps_per_control() const { return steps_per_control_; }
  [[nodiscard]] double control_hz() const { return 1.0 / (timestep_ * steps_per_control_); }

 private:
  [[nodiscard]] WorldSpec world_of(const SceneInstance& scene) const;
  void finish(const WorldConfig& config);  // everything after the robot is read

  RobotSpec robot_;
  std::unique_ptr<RobotKinematics> kinematics_;
  GripperGeometry gripper_;
  SceneOptions scene_;      // (before library_: the library's file is one of its keys)
  ObjectLibrary library_;
  AppearanceOptions appearance_;
  TextureSet textures_;
  std::vector<CameraSpec> cameras_;
  double timestep_ = 0.002;
  int steps_per_control_ = 5;
};

}  // namespace densereward
