#include "core/episode/state_sample.h"

namespace densereward {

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
