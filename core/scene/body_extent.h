// Where a body's geometry lies: its extent along an axis (the plausibility check's lowest and
// highest point of an object, a container's size) and the horizontal centre of its geometry (the
// container region the episode tracker measures Place against, wherever the asset's author put
// its origin).
#pragma once

#include <utility>

#include "core/kinematics/robot_kinematics.h"
#include "densereward/grasp_sampler.h"
#include "densereward/types.h"
#include "densereward/world.h"

namespace densereward {

// The least and greatest coordinate along a unit world `axis` of a body's geometry at `pose` (exact
// for boxes, spheres, cylinders, capsules and meshes' vertices; planes are ignored). {+inf, -inf}
// for a body without geometry. z_extent: its lowest and highest point.
std::pair<double, double> extent_along(const BodySpec& body, const Pose& pose, const Vec3& axis);
inline std::pair<double, double> z_extent(const BodySpec& body, const Pose& pose) {
  return extent_along(body, pose, Vec3::UnitZ());
}

// The centre of the body's geometry in x and y, in the body's frame (z 0: the origin's height is
// kept): the offset from its origin to the middle of the region it covers (0 within a micrometre).
Vec3 horizontal_centre(const BodySpec& body);

// The body's extents along its own x, y and z (m): 0 where it has no geometry.
Vec3 body_size(const BodySpec& body);

// The gripper as its finger links' collision geometry shows it, with the hand open at the home pose:
// the largest opening, the pads' depth along the TCP's approach axis (z) and their width across the
// approach and the closing direction (a finger joint's axis). Without finger geometry the depth and
// width keep GripperGeometry's defaults.
GripperGeometry gripper_geometry(const RobotKinematics& kinematics);

}  // namespace densereward
