// Physical plausibility of the target object's motion, checked on every control step of an
// episode. An engine fault (contacts too soft for a fast object, a solver that explodes, fingers
// that open inside the object) can move an object in a way no real scene would — launch a resting
// object 1.7 m into the air, sink it into the table — while every value stays finite. Such an
// episode must never become data: the runner rejects it with one of the stable reason keys below
// (the numbers go to the detail, so that the statistics count one row per cause).
//
// What is checked, with the `episode:` keys that bound it:
//  - speed of the object's origin (`max_object_speed`, m/s) and its angular speed
//    (`max_object_angular_speed`, rad/s), from consecutive poses;
//  - its acceleration between steps (`max_object_acceleration`, m/s^2);
//  - mechanical energy per kilogram (g z + |v|^2 / 2) gained while no robot link touches it
//    (`max_energy_gain`, J/kg): gravity and contacts with a resting scene can only take energy
//    away; only the robot can give it;
//  - its penetration into anything (`max_penetration`, m): the deepest contact the engine reports,
//    and, over the table, how far the lowest point of its geometry lies below the table top;
//  - tunnelling: over the table with the highest point of its geometry below the top — the whole
//    object went through (checked from its geometry, not its origin, so that a mesh whose origin
//    is not at its centre is judged by where it is).
#pragma once

#include <optional>
#include <string>
#include <utility>

#include "core/scene/body_extent.h"
#include "densereward/types.h"

namespace densereward {

struct PlausibilityLimits {
  double max_speed = 6.0;             // m/s; a fall from a 0.8 m table to the floor reaches 4
  double max_angular_speed = 150.0;   // rad/s; a 3 cm object knocked at 2 m/s spins at about 130
  double max_acceleration = 3000.0;   // m/s^2 between control steps; impacts of dropped objects stay far below
  double max_energy_gain = 0.5;       // J/kg without robot contact: a 5 cm rise, or 1 m/s gained
  double max_penetration = 0.02;      // m
};

// Rejection keys (EpisodeResult::reject_reason); the numbers are in the detail.
namespace implausible {
inline constexpr const char* kSpeed = "physics fault: the object moved implausibly fast";
inline constexpr const char* kAngularSpeed = "physics fault: the object spun implausibly fast";
inline constexpr const char* kAcceleration = "physics fault: the object accelerated implausibly";
inline constexpr const char* kEnergy = "physics fault: the object gained energy without robot contact";
inline constexpr const char* kPenetration = "physics fault: the object penetrated the scene";
inline constexpr const char* kTunnelled = "physics fault: the object went through the table";
}  // namespace implausible

struct Implausible {
  std::string key;     // one of implausible::k*
  std::string detail;  // the measured value, the limit and when
};

// Fed the object's state after every control step, in time order.
class PlausibilityCheck {
 public:
  explicit PlausibilityCheck(PlausibilityLimits limits, double gravity = 9.81) : l_(limits), g_(gravity) {}

  // `robot_contact`: a robot link touches the object; `penetration`: the deepest penetration of
  // the object the engine reports (m, >= 0). The first violation, or nullopt.
  std::optional<Implausible> sample(double time, const Pose& object, bool robot_contact, double penetration);

 private:
  PlausibilityLimits l_;
  double g_;
  bool have_pose_ = false, have_velocity_ = false;
  double t_ = 0;
  Pose pose_ = Pose::Identity();
  Vec3 v_ = Vec3::Zero();
  double e_min_ = 0;  // the least energy since the robot last touched the object
  bool e_valid_ = false;
};

}  // namespace densereward
