#include "core/episode/state_sample.h"

#include "core/common/errors.h"
#include "core/scene/body_extent.h"

namespace densereward {

TrackedParts tracked_parts(const WorldSpec& world, const SceneInstance& scene, const std::string& what) {
  TrackedParts p;
  for (size_t i = 0; i < world.bodies.size(); ++i) {
    const BodySpec& b = world.bodies[i];
    if (b.name == scene.target) p.object = static_cast<int>(i);
    if (b.name == scene.container) p.container = static_cast<int>(i);
    if (b.role == BodySpec::Role::kTable) p.table = static_cast<int>(i);
  }
  if (p.object < 0 || p.container < 0) throw RunError(what + " has no target or container");
  p.bodies = {scene.target, scene.container, horizontal_centre(world.bodies[static_cast<size_t>(p.container)])};
  return p;
}

StateSample sample_state(const PhysicsBackend& physics, const RobotKinematics& kinematics, const SampledBodies& bodies,
                         const ContactProbe& probe, bool in_collision, bool releasing) {
  const RobotState rs = physics.robot_state();
  StateSample s;
  s.time = physics.time();
  s.ee_position = kinematics.ee_pose(rs.arm_positions).translation();
  s.object_position = physics.body_pose(bodies.object)->translation();
  s.container_position = *physics.body_pose(bodies.container) * bodies.container_centre;
  s.gripper_opening = rs.gripper_opening;
  const std::vector<Contact> contacts = physics.contacts();
  const ContactFacts f = probe.read(contacts);
  s.finger_contacts = f.finger_contacts();
  s.object_on_table = f.object_on_table;
  s.colliding = f.colliding();
  if (s.colliding && !in_collision) s.collision_detail = probe.collision_text(contacts);
  s.releasing = releasing;
  return s;
}

}  // namespace densereward
