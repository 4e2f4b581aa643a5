// Forward kinematics, Jacobians and inverse kinematics of a RobotSpec, shared by every backend,
// the planner's scene and the renderer (so every engine sees the same robot geometry).
//
// IK is damped least squares with joint limits enforced at every iteration, a null-space pull
// toward the seed configuration (so solutions stay near the arm's current posture) and seeded
// random restarts. It answers with success or a failure and its reason, never a silent best effort.
// Written here rather than taken from Orocos KDL: KDL's position solvers do not respect joint
// limits during the iteration, and the pipeline needs limit-respecting, reproducible answers.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "densereward/world.h"

namespace densereward {

// Which finger each part of the gripper belongs to: the child link of every finger joint (listed, or
// mimicking one) and every link welded to it by fixed joints (robosuite's finger pads are bodies of
// their own), mapped to that child link's name. A finger is one finger however many links it has.
std::map<std::string, std::string> finger_parts(const RobotSpec& spec);

class RobotKinematics {
 public:
  explicit RobotKinematics(const RobotSpec& spec);

  [[nodiscard]] int dof() const { return static_cast<int>(lower_.size()); }
  [[nodiscard]] const VecX& lower_limits() const { return lower_; }
  [[nodiscard]] const VecX& upper_limits() const { return upper_; }
  [[nodiscard]] const VecX& velocity_limits() const { return velocity_; }
  [[nodiscard]] const RobotSpec& spec() const { return spec_; }
  // Gripper opening (m, between the fingers) to each finger joint's position.
  [[nodiscard]] double finger_position(double opening) const;
  [[nodiscard]] double max_opening() const { return max_opening_; }

  // World poses of every link, in spec().links order.
  [[nodiscard]] std::vector<Pose> link_poses(const VecX& q, double finger_position) const;
  [[nodiscard]] Pose ee_pose(const VecX& q) const;
  // 6 x dof geometric Jacobian of the end-effector in the world frame: rows (v, omega).
  [[nodiscard]] Eigen::MatrixXd jacobian(const VecX& q) const;

  struct IkOptions {
    int max_iterations = 150;
    int restarts = 16;
    double position_tolerance = 1e-4;  // metres
    double rotation_tolerance = 1e-3;  // radians
    double damping = 0.02;
    std::uint64_t seed = 0;
  };
  struct IkResult {
    bool ok = false;
    VecX q;
    double position_error = 0, rotation_error = 0;
    int iterations = 0;
    std::string reason;  // why it failed
  };
  [[nodiscard]] IkResult solve_ik(const Pose& target, const VecX& seed_q,
                                  const IkOptions& options) const;
  [[nodiscard]] IkResult solve_ik(const Pose& target, const VecX& seed_q) const {
    return solve_ik(target, seed_q, IkOptions());
  }

 private:
  struct ChainJoint {
    Pose origin;
    Vec3 axis;
    bool prismatic = false;
    int q_index = -1;  // -1: held at 0 (fixed, or a moving joint that is not an arm joint)
  };
  struct TreeJoint {
    int parent_link = -1, child_link = -1;
    Pose origin;
    Vec3 axis;
    JointSpec::Type type = JointSpec::Type::kFixed;
    int arm_index = -1;       // arm joint value
    bool finger = false;      // finger joint value
    double multiplier = 1.0;  // value = multiplier * source + offset
    double offset = 0.0;
  };
  static Pose motion(const Vec3& axis, bool prismatic, double value);
  void ee_and_frames(const VecX& q, Pose& ee, std::vector<Pose>* joint_frames) const;

  RobotSpec spec_;
  std::vector<ChainJoint> chain_;
  std::vector<TreeJoint> tree_;
  VecX lower_, upper_, velocity_;
  double max_opening_ = 0.0;
  int finger_count_ = 0;
};

}  // namespace densereward
