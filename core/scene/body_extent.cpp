#include "core/scene/body_extent.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace densereward {
namespace {

// The half-extent of a geometry about its centre along a unit axis `a`, given in the geometry's frame.
double half_extent(const Geometry& g, const Vec3& a) {
  switch (g.type) {
    case Geometry::Type::kBox:
      return 0.5 * (std::abs(a.x()) * g.size.x() + std::abs(a.y()) * g.size.y() + std::abs(a.z()) * g.size.z());
    case Geometry::Type::kSphere: return g.size.x();
    case Geometry::Type::kCylinder:  // axis along local z: the rim's extent beside the axis's
      return std::abs(a.z()) * 0.5 * g.size.y() + g.size.x() * std::sqrt(std::max(0.0, 1.0 - a.z() * a.z()));
    case Geometry::Type::kCapsule: return std::abs(a.z()) * 0.5 * g.size.y() + g.size.x();
    default: return 0.0;
  }
}

}  // namespace

std::pair<double, double> extent_along(const BodySpec& body, const Pose& pose, const Vec3& axis) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Geometry& g : body.geoms) {
    const Pose at = pose * g.origin;
    const Vec3 local = at.linear().transpose() * axis;  // the axis in the geometry's frame
    const double centre = axis.dot(at.translation());
    if (g.type == Geometry::Type::kPlane) continue;
    if (g.type == Geometry::Type::kMesh) {
      if (!g.mesh) continue;
      for (const Eigen::Vector3f& v : g.mesh->vertices) {
        const double d = local.dot(v.cast<double>()) + centre;
        lo = std::min(lo, d);
        hi = std::max(hi, d);
      }
      continue;
    }
    const double h = half_extent(g, local);
    lo = std::min(lo, centre - h);
    hi = std::max(hi, centre + h);
  }
  return {lo, hi};
}

Vec3 horizontal_centre(const BodySpec& body) {
  Vec3 c = Vec3::Zero();
  for (int k = 0; k < 2; ++k) {
    const auto [lo, hi] = extent_along(body, Pose::Identity(), Vec3::Unit(k));
    if (std::isfinite(lo) && std::isfinite(hi)) c[k] = 0.5 * (lo + hi);
    // Rounding in the extents of rotated parts leaves ~1e-17 m for a body centred on its origin;
    // that is the origin (so that targets computed from it are those computed from the origin).
    if (std::abs(c[k]) < 1e-9) c[k] = 0.0;
  }
  return c;
}

Vec3 body_size(const BodySpec& body) {
  Vec3 size = Vec3::Zero();
  for (int k = 0; k < 3; ++k) {
    const auto [lo, hi] = extent_along(body, Pose::Identity(), Vec3::Unit(k));
    if (std::isfinite(lo) && std::isfinite(hi)) size[k] = hi - lo;
  }
  return size;
}

GripperGeometry gripper_geometry(const RobotKinematics& kin) {
  GripperGeometry g;
  g.max_opening = kin.max_opening();
  const RobotSpec& robot = kin.spec();
  const std::vector<Pose> links = kin.link_poses(robot.home, kin.finger_position(kin.max_opening()));
  const Pose ee = kin.ee_pose(robot.home);
  const Vec3 approach = ee.linear().col(2);
  Vec3 closing = ee.linear().col(1);
  auto link_index = [&](const std::string& name) {
    for (size_t i = 0; i < robot.links.size(); ++i)
      if (robot.links[i].name == name) return static_cast<int>(i);
    return -1;
  };
  // The closing direction: the first listed finger joint's axis; the pads: every part of every finger.
  for (const JointSpec& j : robot.joints) {
    if (std::find(robot.finger_joints.begin(), robot.finger_joints.end(), j.name) == robot.finger_joints.end()) continue;
    if (const int parent = link_index(j.parent); parent >= 0)
      closing = (links[static_cast<size_t>(parent)] * j.origin).linear() * j.axis.normalized();
    break;
  }
  std::vector<int> fingers;
  for (const auto& [link, finger] : finger_parts(robot))
    if (const int i = link_index(link); i >= 0) fingers.push_back(i);
  const Vec3 across = approach.cross(closing).normalized();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, width = 0;
  for (int f : fingers) {
    BodySpec pad;
    pad.geoms = robot.links[static_cast<size_t>(f)].collisions;
    const Pose& at = links[static_cast<size_t>(f)];
    const auto [a, b] = extent_along(pad, at, approach);
    lo = std::min(lo, a);
    hi = std::max(hi, b);
    const auto [c, d] = extent_along(pad, at, across);
    if (std::isfinite(c) && std::isfinite(d)) width = std::max(width, d - c);
  }
  if (std::isfinite(lo) && std::isfinite(hi) && hi > lo) g.finger_depth = hi - lo;
  if (width > 0) g.finger_width = width;
  return g;
}

}  // namespace densereward
