// BulletBackend: Bullet 3 (double precision, Debian's build) behind the physics-backend interface.
//
// Debian's Bullet ships no URDF importer, so the robot is built here from the WorldSpec (which
// the core read from the URDF with urdfdom, meshes with assimp): one btMultiBody with a fixed
// base, one link per moving joint (links hanging by fixed joints are merged into their parent,
// see plugins/common/multibody), each link's frame at its COM along its principal axes, so the
// URDF's full inertia tensors are kept exactly. This follows the measured grasp notes: btMultiBody
// fingers with velocity motors limited to the grip force, mimic fingers coupled by a gear
// constraint, 1 mm collision margins. Scene bodies are btRigidBody compounds.
//
// State save/restore is exact: a saved state holds every joint coordinate and velocity, every
// rigid body's pose and velocity and the command in force. Bullet's contact caches (the solver's
// warm start and the broadphase's pair order) cannot be copied, so save() and restore() both start
// them afresh: the continuation after restore() is then bit-identical to the one after save().
// The price is that a run that saves takes a different last-bit path from one that never saves.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "densereward/params.h"
#include "densereward/physics_backend.h"

namespace densereward {

struct BulletOptions {
  int solver_iterations = 10;
  double friction = 1.0;
  double rolling_friction = 1e-4;
  double spinning_friction = 5e-3;
  double margin = 0.001;
  double grip_force = 10.0;
  double arm_gain = 60.0;      // 1/s: velocity command per radian of tracking error
  double finger_gain = 20.0;   // 1/s
  double finger_speed = 0.2;   // m/s
  double mimic_impulse = 100.0;  // N: force the gear coupling of mimic fingers may use
};

class BulletBackend final : public PhysicsBackend, public StateStore {
 public:
  using Interface = PhysicsBackend;
  static constexpr const char* kName = "bullet";
  static constexpr const char* kDoc = "Bullet 3 (double precision): btMultiBody robot built from the URDF";
  static ParamList declare_params();
  explicit BulletBackend(const Params& params);
  explicit BulletBackend(const BulletOptions& options);
  ~BulletBackend() override;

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

  // For the benchmark that compares the plugin with Bullet's own stepping loop.
  void step_engine_only(int n);

  struct World;  // the Bullet objects (kept out of this header so users need no Bullet headers)

 private:
  BulletOptions o_;
  std::unique_ptr<World> w_;
};

}  // namespace densereward
