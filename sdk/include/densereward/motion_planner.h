// MotionPlanner: joint-space paths between arm configurations.
//
// Contract for a plugin author:
//  - The core hands the planner a PlanningScene: the arm's joint limits and a state validity
//    check (robot against the scene, collision avoidance as the request asks). The planner never
//    talks to the physics backend and never reads the robot file itself.
//  - plan() returns a time-parameterised trajectory from `start` to `goal` that respects the
//    joint velocity and acceleration limits of the request, or an error value ("no path within
//    30000 collision checks"). With `avoid_collisions == false` the validity check only enforces joint limits, so
//    the path may cut through the scene: that is how the collision failure mode is made.
//  - `cartesian_line` asks for a straight end-effector line (approach, lift, lower); a planner
//    that cannot honour it returns an error.
//  - Random draws come only from `seed`, so the same request gives the same path. Bound the search
//    by work done (e.g. collision checks), not by seconds alone: a bound in seconds ends it at
//    another point on a slower or busier machine, and the episode then differs.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "densereward/status.h"
#include "densereward/types.h"

namespace densereward {

// What the core offers a planner about the robot and the scene.
class PlanningScene {
 public:
  virtual ~PlanningScene() = default;
  [[nodiscard]] virtual int dof() const = 0;
  [[nodiscard]] virtual const VecX& lower_limits() const = 0;
  [[nodiscard]] virtual const VecX& upper_limits() const = 0;
  // True when `q` is within limits and, if `avoid_collisions`, free of collisions.
  [[nodiscard]] virtual bool is_valid(const VecX& q, bool avoid_collisions) const = 0;
  // Forward kinematics of the end-effector (TCP) frame.
  [[nodiscard]] virtual Pose ee_pose(const VecX& q) const = 0;
  // Inverse kinematics near `seed_q`; an error when the pose is out of reach or limits.
  [[nodiscard]] virtual Result<VecX> solve_ik(const Pose& target, const VecX& seed_q) const = 0;
};

struct PlanRequest {
  VecX start, goal;
  bool avoid_collisions = true;
  bool cartesian_line = false;  // straight line of the TCP from FK(start) to FK(goal)
  double time_limit = 0.0;      // wall-clock bound the caller asks for (s); 0: the planner's own
  VecX max_velocity, max_acceleration;  // per joint; empty means the scene's defaults
  std::uint64_t seed = 0;
};

struct Trajectory {
  std::vector<double> times;     // seconds from the start, strictly increasing, times[0] == 0
  std::vector<VecX> positions;   // one per time
  std::vector<VecX> velocities;  // one per time
  [[nodiscard]] double duration() const { return times.empty() ? 0.0 : times.back(); }
};

class MotionPlanner {
 public:
  static constexpr const char* kKind = "planner";
  static constexpr std::uint32_t kInterfaceVersion = 1;

  MotionPlanner() = default;
  MotionPlanner(const MotionPlanner&) = delete;
  MotionPlanner& operator=(const MotionPlanner&) = delete;
  virtual ~MotionPlanner() = default;

  virtual Result<Trajectory> plan(const PlanningScene& scene, const PlanRequest& request) = 0;
};

}  // namespace densereward
