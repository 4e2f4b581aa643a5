// slip: a seventh failure mode written outside the DenseReward source tree; beside: an eighth, which
// changes a segment's goal (below).
//
// Perturbation: while the object is being lifted, the fingers ease open a little, so the object
// slips out of the grasp and falls back to the table. The episode ends after the slip.
// Validity: the object left the table, then dropped during Lift, and lies near where it started.
// Curve `cliff` (in this library too): progress until the slip, then a sudden fall to a floor
// that stays flat: the lifted object is lost at once, not gradually.
#include <densereward/curve_math.h>
#include <densereward/episode_checks.h>
#include <densereward/failure_mode.h>
#include <densereward/plugin.h>
#include <densereward/reward_curve.h>

#include <cmath>
#include <random>

namespace {

using namespace densereward;

class SlipMode final : public FailureMode {
 public:
  using Interface = FailureMode;
  static constexpr const char* kName = "slip";
  static constexpr const char* kDoc = "the grip eases during Lift and the object slips out (example out-of-tree mode)";
  static ParamList declare_params() {
    return {param_double("ease_min", 0.006, 0.0, 0.05, "least extra opening during the lift (m)"),
            param_double("ease_max", 0.012, 0.0, 0.05, "greatest extra opening (m)"),
            param_double("max_drift", 0.06, 0.0, 1.0, "validity: the object lies at most this far from its start (m)")};
  }
  explicit SlipMode(const Params& p)
      : lo_(p.get_double("ease_min")), hi_(p.get_double("ease_max")), drift_(p.get_double("max_drift")) {}

  void on_episode_start(EpisodeContext& ctx) override {
    ease_ = std::uniform_real_distribution<double>(lo_, hi_)(*ctx.rng);
  }
  void on_control(EpisodeContext& ctx, JointCommand& cmd) override {
    if (ctx.phase == Phase::kLift) cmd.gripper_opening = ctx.gripper_opening + ease_;
  }
  Reaction on_event(EpisodeContext&, const Event& e) override {
    return e.type == events::kDrop ? Reaction::kEnd : Reaction::kContinue;
  }
  Verdict validate(const EpisodeRecord& r) const override {
    const auto lift = checks::frame_of(r, events::kLiftOff);
    const auto drop = checks::frame_of(r, events::kDrop);
    if (!lift) return Verdict::reject("object never left the table");
    if (!drop) return Verdict::reject("object did not slip");
    if (r.frames[static_cast<size_t>(*drop)].phase != Phase::kLift) return Verdict::reject("slipped outside Lift");
    const double drift = (r.frames.back().object_pose.translation() - r.object_initial_pose.translation()).head<2>().norm();
    if (drift > drift_) return Verdict::reject("object landed far from its start");
    return Verdict::accept();
  }
  CurveRequest curve(const EpisodeRecord& r) const override {
    return CurveRequest::at_event("cliff", r.events, events::kDrop);
  }

 private:
  double lo_, hi_, drift_, ease_ = 0.008;
};

// beside: the Transport segment's goal is moved sideways, so the object is carried past the container
// and set down on the table beside it. on_plan_request receives each segment's PlanRequest with
// `start` (the joints where the previous motion ended) and `goal` (joints from IK of the runner's
// target; failure_mode.h lists them per segment); changing `goal` changes where the arm goes, and
// the next segment starts there (Release lowers the hand straight down from the moved goal).
class BesideMode final : public FailureMode {
 public:
  using Interface = FailureMode;
  static constexpr const char* kName = "beside";
  static constexpr const char* kDoc = "the transport goal is moved past the container; the object is set down beside it";
  static ParamList declare_params() {
    return {param_double("offset_min", 0.16, 0.05, 0.5, "least horizontal offset of the transport goal (m)"),
            param_double("offset_max", 0.22, 0.05, 0.5, "greatest offset (m)"),
            param_double("min_miss", 0.1, 0.0, 1.0, "validity: the object ends at least this far from the container (m)")};
  }
  explicit BesideMode(const Params& p)
      : lo_(p.get_double("offset_min")), hi_(p.get_double("offset_max")), min_miss_(p.get_double("min_miss")) {}

  void on_plan_request(EpisodeContext& ctx, Segment s, PlanRequest& r) override {
    if (s != Segment::kTransport || ctx.scene == nullptr) return;
    // The runner's goal holds the hand over the container; move that pose sideways, in a random
    // horizontal direction, and solve for the joints (the runner's goal seeds the IK).
    const double angle = std::uniform_real_distribution<double>(-M_PI, M_PI)(*ctx.rng);
    const double offset = std::uniform_real_distribution<double>(lo_, hi_)(*ctx.rng);
    Pose target = ctx.scene->ee_pose(r.goal);
    target.translation() += offset * Vec3(std::cos(angle), std::sin(angle), 0.0);
    if (Result<VecX> q = ctx.scene->solve_ik(target, r.goal)) r.goal = *q;  // out of reach: the original goal
  }
  Verdict validate(const EpisodeRecord& r) const override {
    if (const char* why = checks::unplaced_reason(r, 0.03, 1e9); *why != '\0') return Verdict::reject(why);
    if (!checks::frame_of(r, events::kReleaseAway)) return Verdict::reject("object not released away from the container");
    if (checks::final_distance_to_container(r) < min_miss_) return Verdict::reject("object set down in the container");
    return Verdict::accept();
  }
  CurveRequest curve(const EpisodeRecord& r) const override {
    return CurveRequest::at_event("cliff", r.events, events::kReleaseAway);
  }

 private:
  double lo_, hi_, min_miss_;
};

class CliffCurve final : public RewardCurve {
 public:
  using Interface = RewardCurve;
  static constexpr const char* kName = "cliff";
  static constexpr const char* kDoc = "progress until the failure, then a sudden fall to a flat floor";
  static ParamList declare_params() {
    return {param_double("floor_fraction", 0.3, 0.0, 1.0, "the floor as a fraction of the reward at the failure")};
  }
  explicit CliffCurve(const Params& p) : fraction_(p.get_double("floor_fraction")) {}
  Result<std::vector<double>> label(const CurveInput& in) const override {
    const auto it = in.anchors.find("failure");
    if (it == in.anchors.end()) return Status::error("cliff needs the anchor 'failure'");
    std::vector<double> out = curve_math::running_max(in.progress);
    const size_t f = std::min(static_cast<size_t>(std::max(it->second, 0)), out.size() ? out.size() - 1 : 0);
    const double floor = out.empty() ? 0.0 : out[f] * fraction_;
    for (size_t t = f + 1; t < out.size(); ++t) out[t] = floor;
    return out;
  }

 private:
  double fraction_;
};

}  // namespace

DENSEREWARD_PLUGIN("slip", "1.0.0", SlipMode, BesideMode, CliffCurve)
