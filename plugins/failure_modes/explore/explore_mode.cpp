// explore: the exploration source. Instead of a planned pick-and-place the mode drives the arm
// itself in the MPC action space (densereward/arm_action.h): from the home pose, `steps` actions,
// each a TCP translation of {-step, 0, +step}^3 with the orientation kept or a gripper toggle,
// running `action_time` seconds. Each episode draws its share of goal-directed actions from
// [goal_share_min, goal_share_max]; the others are drawn uniformly from the 28. A goal-directed
// action moves towards what the task needs next (the object; up, once it is held; above the
// container, once lifted) and toggles the gripper where the task would (closing at the object,
// opening over the container or when closed on nothing). Actions that would take the TCP out of
// the workspace box are not drawn. With `decoy_share`, that share of the episodes heads for a decoy
// instead of the object: a point at the object's height, `decoy_distance` away from it on the
// table, where a goal-directed action closes the gripper on nothing (and opens it again). Those
// episodes put the hand low over the table away from the object, a state a planned approach never
// reaches and MPC does; such an episode's notes hold `decoy_distance`. With
// `container_decoy_share`, that share of the decoys is the container itself (its centre, at the
// object's height): the hand goes to the plate instead of the object, the failure MPC's learned
// rows show where the plate lies on the way to the object; those episodes' notes also hold
// `decoy_container` = 1. The episodes are labelled with `follow` by default: the same phase-aware
// progress as every other episode, falling where the hand moves away.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "densereward/failure_mode.h"
#include "densereward/number_text.h"
#include "densereward/plugin.h"

namespace {

using namespace densereward;

// A uniform double in [0, 1) from the generator's raw output (the same draws with any standard
// library; std's distributions are implementation-defined).
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

class ExploreMode final : public FailureMode {
 public:
  using Interface = FailureMode;
  static constexpr const char* kName = "explore";
  static constexpr const char* kDoc =
      "exploration source: random and goal-directed end-effector steps from home (the MPC action space)";
  static ParamList declare_params() {
    return {param_int("steps", 15, 1, 1000, "actions per episode"),
            param_double("step", 0.05, 0.001, 0.5, "TCP translation per axis of an action (m; MPC's d)"),
            param_double("action_time", 0.4, 0.02, 10.0, "seconds each action runs (MPC's action_time)"),
            param_double("goal_share_min", 0.0, 0.0, 1.0, "least share of goal-directed actions in an episode"),
            param_double("goal_share_max", 1.0, 0.0, 1.0, "largest share of goal-directed actions in an episode"),
            param_double("grasp_distance", 0.035, 0.0, 0.5, "TCP-object distance at which a goal-directed action closes (m)"),
            param_double("carry_height", 0.15, 0.0, 1.0, "height above the container a held object is carried to (m)"),
            param_double("decoy_share", 0.0, 0.0, 1.0, "share of episodes whose goal-directed actions head for a decoy, not the object"),
            param_doubles("decoy_distance", {0.1, 0.3}, 0.0, 5.0, "horizontal distance range of a decoy from the object (m)"),
            param_double("container_decoy_share", 0.0, 0.0, 1.0,
                         "share of the decoys that are the container (its centre, at the object's height)"),
            param_doubles("x_range", {0.2, 0.8}, -5.0, 5.0, "workspace: TCP x range (m)"),
            param_doubles("y_range", {-0.45, 0.45}, -5.0, 5.0, "workspace: TCP y range (m)"),
            param_doubles("z_range", {0.02, 0.6}, -5.0, 5.0, "workspace: TCP height range above the table top (m)")};
  }

  explicit ExploreMode(const Params& p)
      : steps_(static_cast<int>(p.get_int("steps"))),
        step_(p.get_double("step")),
        action_time_(p.get_double("action_time")),
        share_lo_(p.get_double("goal_share_min")),
        share_hi_(p.get_double("goal_share_max")),
        grasp_distance_(p.get_double("grasp_distance")),
        carry_height_(p.get_double("carry_height")),
        decoy_share_(p.get_double("decoy_share")),
        container_decoy_share_(p.get_double("container_decoy_share")) {
    if (share_lo_ > share_hi_)
      throw std::invalid_argument("goal_share_min (" + number_text(share_lo_) + ") is above goal_share_max (" +
                                  number_text(share_hi_) + ")");
    const std::vector<double> dd = p.get_doubles("decoy_distance");
    if (dd.size() != 2 || !(dd[0] <= dd[1]))
      throw std::invalid_argument("decoy_distance must be [low, high] with low <= high");
    decoy_lo_ = dd[0];
    decoy_hi_ = dd[1];
    const char* names[3] = {"x_range", "y_range", "z_range"};
    for (int a = 0; a < 3; ++a) {
      const std::vector<double> r = p.get_doubles(names[a]);
      if (r.size() != 2 || !(r[0] < r[1]))
        throw std::invalid_argument(std::string(names[a]) + " must be [low, high] with low < high");
      lo_[a] = r[0];
      hi_[a] = r[1];
      // A step must fit the workspace twice over, or most actions would leave it.
      if (2 * step_ > hi_[a] - lo_[a])
        throw std::invalid_argument("step: " + number_text(step_) + " m is outside the workspace: " + names[a] +
                                    " [" + number_text(lo_[a]) + ", " + number_text(hi_[a]) +
                                    "] must be at least two steps wide");
    }
  }

  [[nodiscard]] bool drives_arm() const override { return true; }

  void on_episode_start(EpisodeContext& ctx) override {
    share_ = share_lo_ + (share_hi_ - share_lo_) * uniform(*ctx.rng);
    done_ = 0;
    open_ = true;
    open_width_ = ctx.gripper_opening;
    decoy_.reset();
    if (decoy_share_ > 0 && uniform(*ctx.rng) < decoy_share_) {  // no draw without decoys: episodes as before
      const Vec3 obj = ctx.object_pose.translation();
      const double angle = 2 * M_PI * uniform(*ctx.rng);
      const double r = decoy_lo_ + (decoy_hi_ - decoy_lo_) * uniform(*ctx.rng);
      Vec3 d = obj + r * Vec3(std::cos(angle), std::sin(angle), 0.0);
      // No draw without container decoys: the point decoys' episodes stay as they were.
      if (container_decoy_share_ > 0 && uniform(*ctx.rng) < container_decoy_share_) {
        const Vec3 c = ctx.container_pose * ctx.container_centre;
        d = Vec3(c.x(), c.y(), obj.z());
        ctx.notes["decoy_container"] = 1.0;
      }
      for (int a = 0; a < 2; ++a) d[a] = std::clamp(d[a], lo_[a], hi_[a]);  // in the workspace box
      decoy_ = d;
      ctx.notes["decoy_distance"] = (d - obj).head<2>().norm();  // in the episode's notes attribute
    }
  }

  std::optional<ArmAction> next_action(EpisodeContext& ctx) override {
    if (done_++ >= steps_) return std::nullopt;
    const bool directed = uniform(*ctx.rng) < share_;
    const ArmAction a = directed ? toward_goal(ctx) : at_random(ctx);
    if (a.toggle_gripper) open_ = !open_;
    return a;
  }

  Verdict validate(const EpisodeRecord& r) const override {
    if (r.frames.size() < 2) return Verdict::reject("no frames recorded");
    return Verdict::accept();
  }

  CurveRequest curve(const EpisodeRecord&) const override {
    CurveRequest c;
    c.curve = "follow";
    return c;
  }

 private:
  // MPC's 28 candidates (densereward/arm_action.h), with this mode's step and duration.
  std::vector<ArmAction> actions() const { return candidate_actions(step_, action_time_); }

  // How far `p` lies outside the workspace box (0 inside).
  double outside(const Vec3& p, double table) const {
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double v = a == 2 ? p[a] - table : p[a];
      const double e = std::max({lo_[a] - v, v - hi_[a], 0.0});
      d2 += e * e;
    }
    return std::sqrt(d2);
  }
  // An action is allowed when it keeps the TCP in the box or brings it closer to it.
  bool allowed(const ArmAction& a, const EpisodeContext& ctx) const {
    const Vec3 p = ctx.ee_pose.translation();
    const double now = outside(p, ctx.table_height);
    const double after = outside(p + a.translation, ctx.table_height);
    return after == 0.0 || after < now;
  }

  ArmAction at_random(const EpisodeContext& ctx) const {
    std::vector<ArmAction> ok;
    for (const ArmAction& a : actions())
      if (a.toggle_gripper || allowed(a, ctx)) ok.push_back(a);
    return ok[static_cast<size_t>((*ctx.rng)() % ok.size())];
  }

  ArmAction toward_goal(const EpisodeContext& ctx) const {
    const Vec3 ee = ctx.ee_pose.translation();
    const Vec3 obj = ctx.object_pose.translation();
    const bool closed = !open_;
    const bool touching = ctx.phase >= Phase::kGrasp;
    ArmAction toggle{Vec3::Zero(), true, action_time_};
    Vec3 goal = decoy_ && !touching ? *decoy_ : obj;
    if (ctx.phase >= Phase::kLift) {
      // Carrying: above the container, then open there.
      goal = ctx.container_pose * ctx.container_centre + Vec3(0, 0, carry_height_);
      if (closed && (ee.head<2>() - goal.head<2>()).norm() < step_) return toggle;
    } else if (closed) {
      // Closed on the object: lift it; closed on nothing (the fingers still wide apart or nothing
      // touched): open again.
      if (!touching || ctx.gripper_opening < 0.1 * open_width_) return toggle;
      goal = ee + Vec3(0, 0, 2 * step_);
    } else if ((ee - goal).norm() < grasp_distance_) {
      return toggle;
    }
    double best = 1e300;
    ArmAction choice = toggle;
    for (const ArmAction& a : actions()) {
      if (a.toggle_gripper || !allowed(a, ctx)) continue;
      const double d = (ee + a.translation - goal).norm();
      if (d < best - 1e-12) {
        best = d;
        choice = a;
      }
    }
    return choice;
  }

  int steps_;
  double step_, action_time_, share_lo_, share_hi_, grasp_distance_, carry_height_, decoy_share_;
  double container_decoy_share_;
  double decoy_lo_ = 0, decoy_hi_ = 0;
  std::array<double, 3> lo_{}, hi_{};
  std::optional<Vec3> decoy_;  // this episode's decoy, if it has one
  double share_ = 0.5, open_width_ = 0.08;
  int done_ = 0;
  bool open_ = true;
};

}  // namespace

DENSEREWARD_PLUGIN("explore", "0.1.0", ExploreMode)
