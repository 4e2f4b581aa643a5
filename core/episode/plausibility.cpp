#include "core/episode/plausibility.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace densereward {
namespace {

std::string fmt(double v, int digits = 3) {
  std::ostringstream os;
  os.precision(digits);
  os << v;
  return os.str();
}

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

std::optional<Implausible> PlausibilityCheck::sample(double time, const Pose& object, bool robot_contact,
                                                     double penetration) {
  const auto when = [&] { return " at t = " + fmt(time) + " s"; };
  if (penetration > l_.max_penetration)
    return Implausible{implausible::kPenetration,
                       fmt(penetration) + " m deep (limit " + fmt(l_.max_penetration) + " m)" + when()};
  const double dt = time - t_;
  if (have_pose_ && dt <= 1e-9) return std::nullopt;  // the same state read again
  std::optional<Implausible> out;
  if (have_pose_) {
    const Vec3 v = (object.translation() - pose_.translation()) / dt;
    const double w = Eigen::AngleAxisd(pose_.linear().transpose() * object.linear()).angle() / dt;
    if (v.norm() > l_.max_speed)
      out = Implausible{implausible::kSpeed, fmt(v.norm()) + " m/s (limit " + fmt(l_.max_speed) + " m/s)" + when()};
    else if (w > l_.max_angular_speed)
      out = Implausible{implausible::kAngularSpeed,
                        fmt(w) + " rad/s (limit " + fmt(l_.max_angular_speed) + " rad/s)" + when()};
    else if (have_velocity_ && (v - v_).norm() / dt > l_.max_acceleration)
      out = Implausible{implausible::kAcceleration,
                        fmt((v - v_).norm() / dt) + " m/s^2 (limit " + fmt(l_.max_acceleration) + " m/s^2)" + when()};
    const double e = g_ * object.translation().z() + 0.5 * v.squaredNorm();
    if (robot_contact || !e_valid_) {
      e_min_ = e;  // the robot may give it energy; the count starts again once it lets go
      e_valid_ = !robot_contact;
    } else if (!out && e - e_min_ > l_.max_energy_gain) {
      out = Implausible{implausible::kEnergy, fmt(e - e_min_) + " J/kg gained (limit " + fmt(l_.max_energy_gain) +
                                                  " J/kg), " + fmt(v.norm()) + " m/s" + when()};
    } else {
      e_min_ = std::min(e_min_, e);
    }
    v_ = v;
    have_velocity_ = true;
  }
  pose_ = object;
  t_ = time;
  have_pose_ = true;
  return out;
}

}  // namespace densereward
