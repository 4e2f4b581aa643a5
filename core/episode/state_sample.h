// The tracker's sample of a live simulation after one control step: the TCP, the target and the
// container, the gripper, and what the contacts say (ContactProbe). MPC's candidate rollouts and the
// RL environment measure the same way through this one function, so that the same state gives the
// same phase and progress in both (the episode runner reads its contacts through the same probe).
#pragma once

#include <string>

#include "core/episode/contact_probe.h"
#include "core/episode/episode_tracker.h"
#include "core/kinematics/robot_kinematics.h"
#include "core/scene/scene_sampler.h"
#include "densereward/physics_backend.h"

namespace densereward {

struct SampledBodies {
  std::string object, container;             // body names in the world
  Vec3 container_centre = Vec3::Zero();      // the container geometry's horizontal centre, in its frame
};

// What of a sampled world the samples read: the target's, the container's and the table's indices
// into world.bodies (the table -1 when there is none), and the bodies sample_state() reads.
struct TrackedParts {
  int object = -1, container = -1, table = -1;
  SampledBodies bodies;
};
// Throws RunError "<what> has no target or container" when the world lacks one of them.
TrackedParts tracked_parts(const WorldSpec& world, const SceneInstance& scene, const std::string& what);

// `in_collision`: the tracker is inside a collision stretch (the detail is read only when one starts);
// `releasing`: the gripper was opened on a lifted object.
StateSample sample_state(const PhysicsBackend& physics, const RobotKinematics& kinematics, const SampledBodies& bodies,
                         const ContactProbe& probe, bool in_collision, bool releasing);

}  // namespace densereward
