#include "core/episode/plausibility.h"

#include <algorithm>
#include <cmath>

#include "densereward/number_text.h"

namespace densereward {
namespace {

std::string fmt(double v) { return number_text(v, 3); }

}  // namespace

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
