// PhysicsBackend: one simulator ("simulator source") behind one interface.
//
// Contract for a plugin author:
//  - build() receives the whole WorldSpec once per episode (robot from URDF, sampled scene) and
//    makes the engine's model from it alone; an unsupported feature (a joint type, a mesh the
//    engine cannot collide) is an error value naming the joint or body and the backend, never a
//    silently different robot.
//  - The instance is owned by one worker thread; it never shares mutable state with another.
//  - Joint position control: set_joint_targets() takes arm joint targets (rad) and velocities
//    (rad/s, for feed-forward), set_gripper() a finger opening (m) with a force limit. step(n)
//    advances n physics steps of WorldSpec::timestep. Determinism: the same spec and the same
//    command sequence give the same trajectory, bit for bit, on the same machine.
//  - Queries are in the world frame: body_pose() of any body of the spec or robot link; poses() of
//    all of them at once in spec order (for the renderer); contacts() lists touching pairs by body
//    name (robot links by link name).
//  - State save/restore is an optional capability (state()). MPC requires it: after restore(),
//    stepping must replay exactly what stepping after save() did.
//  - Exceptions never leave the plugin: catch engine errors and return Status::error.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "densereward/status.h"
#include "densereward/world.h"

namespace densereward {

struct Contact {
  std::string body_a, body_b;  // link or body names
  Vec3 position = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();  // from a to b
  double distance = 0.0;       // negative: penetration
  double normal_force = 0.0;   // newtons, where the engine reports it (0 otherwise)
};

struct RobotState {
  VecX arm_positions, arm_velocities;
  double gripper_opening = 0.0;  // metres between the fingers
};

// An opaque full simulator state, made and read only by the backend that saved it.
class SimState {
 public:
  virtual ~SimState() = default;
};

// Optional capability: full-state save and restore.
class StateStore {
 public:
  virtual ~StateStore() = default;
  virtual std::unique_ptr<SimState> save() const = 0;
  virtual Status restore(const SimState& state) = 0;
};

class PhysicsBackend {
 public:
  static constexpr const char* kKind = "physics";
  static constexpr std::uint32_t kInterfaceVersion = 1;

  PhysicsBackend() = default;
  PhysicsBackend(const PhysicsBackend&) = delete;
  PhysicsBackend& operator=(const PhysicsBackend&) = delete;
  virtual ~PhysicsBackend() = default;

  virtual Status build(const WorldSpec& world) = 0;
  virtual Status step(int n) = 0;
  [[nodiscard]] virtual double time() const = 0;

  virtual void set_joint_targets(const VecX& positions, const VecX& velocities) = 0;
  virtual void set_gripper(double opening, double max_force) = 0;
  [[nodiscard]] virtual RobotState robot_state() const = 0;

  // Places the arm at `q` and the fingers at `opening`, at rest (used after build, and to reset).
  virtual Status set_robot_configuration(const VecX& q, double opening) = 0;

  [[nodiscard]] virtual Result<Pose> body_pose(const std::string& name) const = 0;
  // Every robot link (RobotSpec::links order) and every body (WorldSpec::bodies order), in the
  // world frame: what the renderer needs to draw this engine's state.
  virtual void poses(std::vector<Pose>& links, std::vector<Pose>& bodies) const = 0;
  [[nodiscard]] virtual std::vector<Contact> contacts() const = 0;

  // Optional capabilities; nullptr when the backend lacks them.
  virtual StateStore* state() { return nullptr; }
};

}  // namespace densereward
