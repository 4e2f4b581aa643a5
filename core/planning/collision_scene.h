// CollisionScene: the PlanningScene the core offers motion planners. It checks the robot's
// collision geometry against the scene bodies (and itself) with FCL, for any engine: the same
// geometry the physics backends are built from.
//
// Pairs already touching in the robot's home configuration (the base standing on the table,
// neighbouring links) are never counted, as MoveIt's generated collision matrices do. During a
// grasp the target object can be ignored, and once held it can be attached to the hand so that it
// is carried and checked with the arm.
#pragma once

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "core/kinematics/robot_kinematics.h"
#include "densereward/motion_planner.h"
#include "densereward/world.h"

namespace densereward {

class CollisionScene final : public PlanningScene {
 public:
  // `padding` inflates every scene primitive (metres), for a safety margin in execution.
  CollisionScene(const RobotKinematics& kinematics, const std::vector<BodySpec>& bodies,
                 double padding = 0.01);
  ~CollisionScene() override;
  CollisionScene(const CollisionScene&) = delete;
  CollisionScene& operator=(const CollisionScene&) = delete;

  [[nodiscard]] int dof() const override { return kin_.dof(); }
  [[nodiscard]] const VecX& lower_limits() const override { return kin_.lower_limits(); }
  [[nodiscard]] const VecX& upper_limits() const override { return kin_.upper_limits(); }
  [[nodiscard]] bool is_valid(const VecX& q, bool avoid_collisions) const override;
  [[nodiscard]] Pose ee_pose(const VecX& q) const override { return kin_.ee_pose(q); }
  [[nodiscard]] Result<VecX> solve_ik(const Pose& target, const VecX& seed_q) const override;

  // Where the scene bodies are now (objects move during an episode).
  void set_body_pose(const std::string& body, const Pose& pose);
  // Bodies the robot may touch (the target while grasping it).
  void set_ignored(std::set<std::string> bodies) { ignored_ = std::move(bodies); }
  // Carry `body` rigidly with the end-effector from the current configuration `q`; empty to drop.
  void attach(const std::string& body, const VecX& q);
  void detach();
  // The finger opening used for the finger links' geometry.
  void set_gripper_opening(double opening) { finger_position_ = kin_.finger_position(opening); }

  // The first colliding pair at q, for messages and tests ("" when free).
  [[nodiscard]] std::string first_collision(const VecX& q) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  const RobotKinematics& kin_;
  std::set<std::string> ignored_;
  std::string attached_;
  Pose attached_offset_ = Pose::Identity();
  double finger_position_ = 0.0;
};

}  // namespace densereward
