// ompl: joint-space motion planning with OMPL (RRTConnect by default), a deterministic greedy
// shortcut, straight-line Cartesian segments through IK, and time parameterisation that respects
// each joint's velocity and acceleration limits.
//
// Determinism: OMPL's samplers draw from a process-wide seed sequence, so two identical requests
// would get different paths depending on what ran before. This plugin installs its own state
// sampler, seeded from the request, and shortcuts paths itself (OMPL's PathSimplifier draws from
// its own generator too); the same request therefore gives the same trajectory.
#include <ompl/base/StateSampler.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/kpiece/BKPIECE1.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "densereward/motion_planner.h"
#include "densereward/plugin.h"

namespace {

using namespace densereward;
namespace ob = ompl::base;
namespace og = ompl::geometric;

// Uniform sampling from the request's own seed.
class SeededSampler final : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint64_t seed) : ob::StateSampler(space), rng_(seed) {}
  void sampleUniform(ob::State* state) override {
    const auto& b = space_->as<ob::RealVectorStateSpace>()->getBounds();
    auto* s = state->as<ob::RealVectorStateSpace::StateType>();
    for (size_t i = 0; i < b.low.size(); ++i)
      s->values[i] = std::uniform_real_distribution<double>(b.low[i], b.high[i])(rng_);
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const auto& b = space_->as<ob::RealVectorStateSpace>()->getBounds();
    auto* s = state->as<ob::RealVectorStateSpace::StateType>();
    const auto* n = near->as<ob::RealVectorStateSpace::StateType>();
    for (size_t i = 0; i < b.low.size(); ++i)
      s->values[i] = std::clamp(n->values[i] + std::uniform_real_distribution<double>(-distance, distance)(rng_),
                                b.low[i], b.high[i]);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double stddev) override {
    const auto& b = space_->as<ob::RealVectorStateSpace>()->getBounds();
    auto* s = state->as<ob::RealVectorStateSpace::StateType>();
    const auto* m = mean->as<ob::RealVectorStateSpace::StateType>();
    for (size_t i = 0; i < b.low.size(); ++i)
      s->values[i] = std::clamp(m->values[i] + std::normal_distribution<double>(0.0, stddev)(rng_), b.low[i], b.high[i]);
  }

 private:
  std::mt19937_64 rng_;
};

// Synchronised trapezoidal profile over a path of waypoints. With `stop_at_waypoints` every
// segment starts and ends at rest (exact for sparse planned paths); otherwise the whole path is one
// profile along its joint-space length (for dense Cartesian paths).
Trajectory parameterise(const std::vector<VecX>& path, const VecX& vmax, const VecX& amax,
                        bool stop_at_waypoints, double sample_dt) {
  Trajectory t;
  const int n = static_cast<int>(vmax.size());
  auto profile = [](double d, double v, double a) {  // time to cover d from rest to rest
    if (d <= 0) return 0.0;
    const double t_acc = v / a;
    if (a * t_acc * t_acc >= d) return 2.0 * std::sqrt(d / a);  // triangular
    return 2 * t_acc + (d - a * t_acc * t_acc) / v;
  };
  // Each piece: from path[i] to path[j] with a rest-to-rest normalised profile u(t) in [0,1].
  struct Piece {
    size_t from, to;
    double duration, t_acc;
  };
  std::vector<Piece> pieces;
  auto piece_time = [&](const VecX& delta, double& t_acc) {
    double T = 0;
    t_acc = 0;
    for (int k = 0; k < n; ++k) {
      const double d = std::abs(delta[k]);
      const double Tk = profile(d, vmax[k], amax[k]);
      if (Tk > T) {
        T = Tk;
        t_acc = std::min(vmax[k] / amax[k], T / 2);
      }
    }
    return T;
  };
  if (stop_at_waypoints) {
    for (size_t i = 0; i + 1 < path.size(); ++i) {
      double ta = 0;
      const double T = piece_time(path[i + 1] - path[i], ta);
      if (T > 0) pieces.push_back({i, i + 1, T, ta});
    }
  }
  // Samples.
  t.times.push_back(0.0);
  t.positions.push_back(path.front());
  t.velocities.push_back(VecX::Zero(n));
  double clock = 0.0;
  if (stop_at_waypoints) {
    for (const Piece& p : pieces) {
      const VecX delta = path[p.to] - path[p.from];
      const double T = p.duration, ta = p.t_acc;
      const double vpeak = 1.0 / (T - ta);  // normalised: u(T) = 1
      for (double s = sample_dt; s < T + 1e-12; s += sample_dt) {
        const double tt = std::min(s, T);
        double u, du;
        if (tt < ta) {
          u = 0.5 * vpeak / ta * tt * tt;
          du = vpeak / ta * tt;
        } else if (tt > T - ta) {
          const double r = T - tt;
          u = 1.0 - 0.5 * vpeak / ta * r * r;
          du = vpeak / ta * r;
        } else {
          u = 0.5 * vpeak * ta + vpeak * (tt - ta);
          du = vpeak;
        }
        t.times.push_back(clock + tt);
        t.positions.push_back(path[p.from] + u * delta);
        t.velocities.push_back(du * delta);
        if (tt == T) break;
      }
      if (t.times.back() < clock + T - 1e-12) {
        t.times.push_back(clock + T);
        t.positions.push_back(path[p.to]);
        t.velocities.push_back(VecX::Zero(n));
      }
      clock += T;
    }
    return t;
  }
  // One profile along the cumulative joint-space length.
  std::vector<double> cum{0.0};
  for (size_t i = 0; i + 1 < path.size(); ++i) cum.push_back(cum.back() + (path[i + 1] - path[i]).norm());
  const double L = cum.back();
  if (L <= 0) return t;
  // Path speed limit: every joint within its velocity and acceleration limits along the path.
  double vs = 1e9, as = 1e9;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const double len = cum[i + 1] - cum[i];
    if (len <= 0) continue;
    const VecX dir = (path[i + 1] - path[i]) / len;
    for (int k = 0; k < n; ++k)
      if (std::abs(dir[k]) > 1e-12) {
        vs = std::min(vs, vmax[k] / std::abs(dir[k]));
        as = std::min(as, amax[k] / std::abs(dir[k]));
      }
  }
  const double T = profile(L, vs, as);
  const double ta = std::min(vs / as, T / 2);
  const double vpeak = L / (T - ta);
  size_t seg = 0;
  for (double s = sample_dt;; s += sample_dt) {
    const double tt = std::min(s, T);
    double d, v;
    if (tt < ta) {
      d = 0.5 * vpeak / ta * tt * tt;
      v = vpeak / ta * tt;
    } else if (tt > T - ta) {
      const double r = T - tt;
      d = L - 0.5 * vpeak / ta * r * r;
      v = vpeak / ta * r;
    } else {
      d = 0.5 * vpeak * ta + vpeak * (tt - ta);
      v = vpeak;
    }
    while (seg + 2 < cum.size() && cum[seg + 1] < d) ++seg;
    const double len = cum[seg + 1] - cum[seg];
    const double f = len > 0 ? std::clamp((d - cum[seg]) / len, 0.0, 1.0) : 1.0;
    const VecX dir = len > 0 ? VecX((path[seg + 1] - path[seg]) / len) : VecX(VecX::Zero(n));
    t.times.push_back(tt);
    t.positions.push_back(path[seg] + f * (path[seg + 1] - path[seg]));
    t.velocities.push_back(v * dir);
    if (tt >= T) break;
  }
  return t;
}

class OmplPlanner final : public MotionPlanner {
 public:
  using Interface = MotionPlanner;
  static constexpr const char* kName = "ompl";
  static constexpr const char* kDoc = "OMPL joint-space planning (RRTConnect by default) with Cartesian lines";
  static ParamList declare_params() {
    return {param_choice("algorithm", "RRTConnect", {"RRTConnect", "RRT", "RRTstar", "PRM", "KPIECE1", "BKPIECE1"},
                         "OMPL planner"),
            param_int("max_checks", 30000, 0, {},
                      "collision checks per request before planning gives up (0: no bound; 30,000 "
                      "take about 1.2 s on one core here); the same on every machine, so the same "
                      "request gives the same plan"),
            param_double("time_limit", 30.0, 0.01, 600.0,
                         "wall-clock bound per request (s), a safety net behind max_checks: a plan it "
                         "cuts short depends on the machine's speed"),
            param_double("resolution", 0.01, 1e-4, 0.5, "joint-space step between collision checks (rad)"),
            param_double("velocity_scale", 0.5, 0.01, 1.0, "fraction of each joint's velocity limit to use"),
            param_double("acceleration", 2.0, 0.1, 50.0, "joint acceleration limit (rad/s^2)"),
            param_double("cartesian_step", 0.005, 0.0005, 0.05, "TCP spacing of Cartesian waypoints (m)"),
            param_double("max_joint_jump", 0.2, 0.01, 3.0,
                         "largest joint change between Cartesian waypoints before the line is refused (rad)"),
            param_double("sample_dt", 0.01, 0.001, 0.1, "spacing of trajectory samples (s)")};
  }
  explicit OmplPlanner(const Params& p)
      : algorithm_(p.get_string("algorithm")), max_checks_(static_cast<std::uint64_t>(p.get_int("max_checks"))),
        time_limit_(p.get_double("time_limit")),
        resolution_(p.get_double("resolution")), velocity_scale_(p.get_double("velocity_scale")),
        acceleration_(p.get_double("acceleration")), cartesian_step_(p.get_double("cartesian_step")),
        max_jump_(p.get_double("max_joint_jump")), sample_dt_(p.get_double("sample_dt")) {
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  }

  Result<Trajectory> plan(const PlanningScene& scene, const PlanRequest& r) override {
    try {
      return plan_impl(scene, r);
    } catch (const std::exception& e) {
      return Status::error(std::string("ompl: ") + e.what());
    }
  }

 private:
  Result<Trajectory> plan_impl(const PlanningScene& scene, const PlanRequest& r) {
    const int n = scene.dof();
    if (r.start.size() != n || r.goal.size() != n)
      return Status::error("ompl: start and goal need " + std::to_string(n) + " joint values");
    VecX vmax = r.max_velocity.size() == n ? r.max_velocity : VecX(VecX::Constant(n, 2.0));
    vmax *= velocity_scale_;
    const VecX amax = r.max_acceleration.size() == n ? r.max_acceleration : VecX(VecX::Constant(n, acceleration_));
    auto valid = [&](const VecX& q) { return scene.is_valid(q, r.avoid_collisions); };
    if (!valid(r.start)) return Status::error("ompl: the start configuration is in collision or out of limits");

    std::vector<VecX> path;
    if (r.cartesian_line) {
      const Pose a = scene.ee_pose(r.start), b = scene.ee_pose(r.goal);
      const double dist = (b.translation() - a.translation()).norm();
      const int steps = std::max(1, static_cast<int>(std::ceil(dist / cartesian_step_)));
      const Quat qa(a.linear()), qb(b.linear());
      path.push_back(r.start);
      VecX q = r.start;
      for (int i = 1; i <= steps; ++i) {
        const double f = static_cast<double>(i) / steps;
        Pose p = Pose::Identity();
        p.translation() = a.translation() + f * (b.translation() - a.translation());
        p.linear() = qa.slerp(f, qb).toRotationMatrix();
        Result<VecX> next = scene.solve_ik(p, q);
        if (!next) return Status::error("ompl: Cartesian line has an unreachable point at " +
                                        std::to_string(100 * f) + "% (" + next.message() + ")");
        if ((*next - q).cwiseAbs().maxCoeff() > max_jump_)
          return Status::error("ompl: Cartesian line needs a joint jump at " + std::to_string(100 * f) + "%");
        if (!segment_valid(q, *next, valid))
          return Status::error("ompl: Cartesian line is blocked at " + std::to_string(100 * f) + "%");
        q = *next;
        path.push_back(q);
      }
      return parameterise(path, vmax, amax, false, sample_dt_);
    }

    if (!valid(r.goal)) return Status::error("ompl: the goal configuration is in collision or out of limits");
    if (segment_valid(r.start, r.goal, valid)) {
      path = {r.start, r.goal};
    } else {
      auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(n));
      ob::RealVectorBounds bounds(static_cast<unsigned>(n));
      for (int i = 0; i < n; ++i) {
        bounds.setLow(static_cast<unsigned>(i), scene.lower_limits()[i]);
        bounds.setHigh(static_cast<unsigned>(i), scene.upper_limits()[i]);
      }
      space->setBounds(bounds);
      const std::uint64_t seed = r.seed;
      space->setStateSamplerAllocator(
          [seed](const ob::StateSpace* s) { return std::make_shared<SeededSampler>(s, seed); });
      og::SimpleSetup ss(space);
      std::uint64_t checks = 0;  // the planners here call the checker from this thread only
      ss.setStateValidityChecker([&](const ob::State* s) {
        ++checks;
        const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
        return valid(Eigen::Map<const VecX>(v->values, n));
      });
      ss.getSpaceInformation()->setStateValidityCheckingResolution(resolution_ / space->getMaximumExtent());
      ss.setPlanner(make_planner(ss.getSpaceInformation()));
      ob::ScopedState<> start(space), goal(space);
      for (int i = 0; i < n; ++i) {
        start[static_cast<unsigned>(i)] = r.start[i];
        goal[static_cast<unsigned>(i)] = r.goal[i];
      }
      ss.setStartAndGoalStates(start, goal);
      const double limit = r.time_limit > 0 ? std::min(r.time_limit, time_limit_) : time_limit_;
      // Planning stops at the first of the two bounds. The number of checks is what makes a run
      // reproducible: a bound in seconds ends the search at another point on a slower machine.
      const ob::PlannerTerminationCondition out_of_checks(
          [&] { return max_checks_ > 0 && checks >= max_checks_; });
      const ob::PlannerStatus status =
          ss.solve(ob::plannerOrTerminationCondition(out_of_checks, ob::timedPlannerTerminationCondition(limit)));
      if (status != ob::PlannerStatus::EXACT_SOLUTION) {
        if (max_checks_ > 0 && checks >= max_checks_)
          return Status::error("ompl: " + algorithm_ + " found no path within " + std::to_string(max_checks_) +
                               " collision checks (max_checks)");
        return Status::error("ompl: " + algorithm_ + " found no path within " + std::to_string(limit) +
                             " s (time_limit; " + std::to_string(checks) + " collision checks)");
      }
      for (const ob::State* s : ss.getSolutionPath().getStates()) {
        const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
        path.emplace_back(Eigen::Map<const VecX>(v->values, n));
      }
      path = shortcut(path, valid);
    }
    return parameterise(path, vmax, amax, true, sample_dt_);
  }

  template <class Valid>
  bool segment_valid(const VecX& a, const VecX& b, const Valid& valid) const {
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / resolution_)));
    for (int i = 1; i <= steps; ++i)
      if (!valid(a + (b - a) * (static_cast<double>(i) / steps))) return false;
    return true;
  }

  // Greedy: from each kept waypoint jump to the farthest one reachable in a straight line.
  template <class Valid>
  std::vector<VecX> shortcut(const std::vector<VecX>& path, const Valid& valid) const {
    std::vector<VecX> out{path.front()};
    size_t i = 0;
    while (i + 1 < path.size()) {
      size_t j = path.size() - 1;
      while (j > i + 1 && !segment_valid(path[i], path[j], valid)) --j;
      out.push_back(path[j]);
      i = j;
    }
    return out;
  }

  ob::PlannerPtr make_planner(const ob::SpaceInformationPtr& si) const {
    if (algorithm_ == "RRT") return std::make_shared<og::RRT>(si);
    if (algorithm_ == "RRTstar") return std::make_shared<og::RRTstar>(si);
    if (algorithm_ == "PRM") return std::make_shared<og::PRM>(si);
    if (algorithm_ == "KPIECE1") return std::make_shared<og::KPIECE1>(si);
    if (algorithm_ == "BKPIECE1") return std::make_shared<og::BKPIECE1>(si);
    return std::make_shared<og::RRTConnect>(si);
  }

  std::string algorithm_;
  std::uint64_t max_checks_;
  double time_limit_, resolution_, velocity_scale_, acceleration_, cartesian_step_, max_jump_, sample_dt_;
};

}  // namespace

DENSEREWARD_PLUGIN("ompl", "0.1.0", OmplPlanner)
