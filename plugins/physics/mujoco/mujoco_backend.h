// MujocoBackend: the embedded default simulator (MuJoCo 2.2), built from a WorldSpec.
//
// The model is generated as MJCF from the spec (robot links as nested bodies with hinge/slide
// joints, scene bodies with free joints or welded), compiled in memory. Arm joints are driven by
// position actuators with gains scaled by each joint's effort limit, joint damping, a velocity
// feed-forward and gravity compensation; fingers by force-limited position actuators that hold
// objects (the contact settings come from the measured grasp notes: elliptic cones, impratio 10,
// stiff solref, condim 4).
#pragma once

#include <mujoco/mujoco.h>

#include <map>
#include <string>
#include <vector>

#include "densereward/params.h"
#include "densereward/physics_backend.h"

namespace densereward {

struct MujocoOptions {
  double impratio = 10.0;
  int noslip_iterations = 0;
  std::string cone = "elliptic";
  double solref_time = 0.004;
  double friction = 1.0;
  int condim = 4;
  bool multiccd = false;
  double grip_force = 10.0;
  double stiffness_per_effort = 40.0;  // kp = this * effort limit
  double damping_per_effort = 1.2;     // joint damping = this * effort limit
  double armature = 0.1;
};

class MujocoBackend final : public PhysicsBackend, public StateStore {
 public:
  using Interface = PhysicsBackend;
  static constexpr const char* kName = "mujoco";
  static constexpr const char* kDoc = "MuJoCo 2.2: the embedded default simulator";
  static ParamList declare_params();
  explicit MujocoBackend(const Params& params);
  explicit MujocoBackend(const MujocoOptions& options);
  ~MujocoBackend() override;

  Status build(const WorldSpec& world) override;
  Status step(int n) override;
  [[nodiscard]] double time() const override;
  void set_joint_targets(const VecX& positions, const VecX& velocities) override;
  void set_gripper(double opening, double max_force) override;
  [[nodiscard]] RobotState robot_state() const override;
  Status set_robot_configuration(const VecX& q, double opening) override;
  [[nodiscard]] Result<Pose> body_pose(const std::string& name) const override;
  void poses(std::vector<Pose>& links, std::vector<Pose>& bodies) const override;
  [[nodiscard]] std::vector<Contact> contacts() const override;
  StateStore* state() override { return this; }

  std::unique_ptr<SimState> save() const override;
  Status restore(const SimState& state) override;

  // For benchmarks and tests that compare against raw MuJoCo.
  [[nodiscard]] const mjModel* model() const { return m_; }
  [[nodiscard]] mjData* data() const { return d_; }
  [[nodiscard]] const std::string& mjcf() const { return xml_; }

 private:
  void release();
  void apply_feedforward();
  Pose body_pose_of(int body) const;

  MujocoOptions o_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::string xml_;
  std::vector<int> arm_qpos_, arm_dof_, arm_act_;
  std::vector<int> finger_qpos_, finger_act_;
  std::vector<double> finger_sign_;  // +1, or the mimic multiplier
  std::vector<int> robot_dofs_;      // dofs that get gravity compensation
  std::vector<int> link_body_, scene_body_;
  std::map<std::string, int> body_by_name_;
  std::vector<std::string> body_names_;  // by MuJoCo body id
  VecX target_velocity_;
  double finger_travel_ = 0.04;
  double grip_force_now_ = 10.0;
};

}  // namespace densereward
