// What the Bullet and Simbody backends report the same way, each from its own engine accessors:
// the robot's state, a pose by body or link name, and every pose at once. Plugin-side code:
// depends on the SDK only.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "densereward/physics_backend.h"
#include "densereward/status.h"

namespace densereward::multibody {

// `position(i)` and `velocity(i)` of the i-th arm joint; `finger(k)` the k-th finger's travel.
// The gripper opening is the sum of the fingers' travels.
template <class Position, class Velocity, class Finger>
RobotState robot_state(size_t arm_joints, Position position, Velocity velocity, size_t fingers, Finger finger) {
  RobotState s;
  const auto n = static_cast<Eigen::Index>(arm_joints);
  s.arm_positions.resize(n);
  s.arm_velocities.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    s.arm_positions[i] = position(static_cast<size_t>(i));
    s.arm_velocities[i] = velocity(static_cast<size_t>(i));
  }
  for (size_t k = 0; k < fingers; ++k) s.gripper_opening += finger(k);
  return s;
}

// The pose of the scene body or robot link called `name` (bodies first); an error naming the
// backend when neither exists.
template <class BodyPose, class LinkPose>
Result<Pose> named_pose(const std::string& backend, const std::string& name, const std::map<std::string, int>& bodies,
                        const std::map<std::string, int>& links, BodyPose body_pose, LinkPose link_pose) {
  if (auto it = bodies.find(name); it != bodies.end()) return body_pose(it->second);
  if (auto it = links.find(name); it != links.end()) return link_pose(it->second);
  return Status::error(backend + ": no body or link named '" + name + "'");
}

// Every link's and body's pose, in WorldSpec order.
template <class LinkPose, class BodyPose>
void all_poses(std::vector<Pose>& links, size_t link_count, LinkPose link_pose, std::vector<Pose>& bodies,
               size_t body_count, BodyPose body_pose) {
  links.resize(link_count);
  bodies.resize(body_count);
  for (size_t l = 0; l < link_count; ++l) links[l] = link_pose(static_cast<int>(l));
  for (size_t b = 0; b < body_count; ++b) bodies[b] = body_pose(static_cast<int>(b));
}

}  // namespace densereward::multibody
