// SimbodyBackend: Simbody 3.7 behind the physics-backend interface.
//
// The robot is a tree of mobilized bodies built from the WorldSpec (pins and sliders for the
// URDF's revolute and prismatic joints, links on fixed joints merged into their parent with exact
// mass properties, see plugins/common/multibody). Arm joints are torque-limited PD servos with
// gravity compensation, fingers force-limited PD servos (grasp notes: kp 1000, kd 5, 10 N), both
// with limit stops. Contact is Simbody's compliant contact: Hertz for spheres, elastic foundation
// for meshes (boxes, cylinders, capsules and mesh files become closed triangle meshes), the table
// top a half-space. Time integration is Runge-Kutta-Merson with error control.
//
// Simbody's friction has no true static regime (a regularised Stribeck curve): a held object
// creeps down at a rate set by the transition velocity; the grasp notes measured 5-10 mm over a
// transport at the default 0.01 m/s.
//
// State save/restore is exact: a SimTK::State holds everything that determines the future except
// the integrator's step-size history, so save() and restore() both start the integrator afresh.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "densereward/params.h"
#include "densereward/physics_backend.h"

namespace densereward {

struct SimbodyOptions {
  double accuracy = 1e-3;            // integrator relative accuracy
  double stiffness = 1e7;            // contact material stiffness (Pa)
  double dissipation = 1.0;          // Hunt-Crossley dissipation (s/m)
  double friction = 1.0;             // static and dynamic friction
  double transition_velocity = 0.01; // Stribeck transition velocity (m/s)
  double thickness = 0.002;          // elastic-foundation layer thickness (m)
  double mesh_edge = 0.008;          // target edge length of generated meshes (m)
  double grip_force = 10.0;
  double stiffness_per_effort = 40.0;
};

class SimbodyBackend final : public PhysicsBackend, public StateStore {
 public:
  using Interface = PhysicsBackend;
  static constexpr const char* kName = "simbody";
  static constexpr const char* kDoc = "Simbody 3.7: multibody tree from the URDF, compliant contact";
  static ParamList declare_params();
  explicit SimbodyBackend(const Params& params);
  explicit SimbodyBackend(const SimbodyOptions& options);
  ~SimbodyBackend() override;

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

  // For the benchmark that compares the plugin with Simbody's own integration loop.
  void step_engine_only(int n);

  struct World;  // the Simbody system (kept out of this header so users need no Simbody headers)

 private:
  SimbodyOptions o_;
  std::unique_ptr<World> w_;
};

}  // namespace densereward
