// recover: the first approach is planned with collision avoidance off toward a point beside the
// object and below the table top, so the hand strikes the table; at the collision the mode asks
// for a replan, the runner backs the hand off and plans a clear path, and the task completes.
// Valid only when a collision was followed by a replan, a recovery and a successful placement.
// Default curve: dip_recover between the collision and its end.
#include <random>

#include "densereward/episode_checks.h"
#include "densereward/failure_mode.h"
#include "densereward/plugin.h"

namespace {

using namespace densereward;

class RecoverMode final : public FailureMode {
 public:
  using Interface = FailureMode;
  static constexpr const char* kName = "recover";
  static constexpr const char* kDoc = "collide on the first approach, replan a clear path, complete the task";
  static ParamList declare_params() {
    return {param_double("offset_min", 0.08, 0.0, 0.5, "least horizontal offset of the colliding target from the object (m)"),
            param_double("offset_max", 0.14, 0.0, 0.5, "greatest horizontal offset (m)"),
            param_double("depth", 0.02, 0.0, 0.2, "depth of the colliding target below the table top (m)"),
            param_double("min_lift_height", 0.05, 0.0, 1.0, "validity: rise of the object after the grasp (m)"),
            param_double("place_tolerance", 0.08, 0.0, 1.0, "validity: final distance from the container (m)")};
  }
  explicit RecoverMode(const Params& p)
      : lo_(p.get_double("offset_min")), hi_(p.get_double("offset_max")), depth_(p.get_double("depth")),
        min_lift_(p.get_double("min_lift_height")), tolerance_(p.get_double("place_tolerance")) {
    if (lo_ > hi_) throw std::invalid_argument("offset_min must not exceed offset_max");
  }

  void on_episode_start(EpisodeContext&) override {
    collided_ = false;
    perturbed_ = false;
  }

  void on_plan_request(EpisodeContext& ctx, Segment s, PlanRequest& r) override {
    if (s != Segment::kApproach || perturbed_ || ctx.scene == nullptr) return;
    perturbed_ = true;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double angle = 2 * M_PI * u(*ctx.rng);
    const double radius = lo_ + (hi_ - lo_) * u(*ctx.rng);
    Pose target = ctx.scene->ee_pose(r.goal);
    target.translation().x() = ctx.object_pose.translation().x() + radius * std::cos(angle);
    target.translation().y() = ctx.object_pose.translation().y() + radius * std::sin(angle);
    target.translation().z() = ctx.table_height - depth_;
    if (Result<VecX> q = ctx.scene->solve_ik(target, r.goal)) {
      r.goal = *q;
      r.avoid_collisions = false;
    }
  }

  Reaction on_event(EpisodeContext&, const Event& e) override {
    if (e.type != events::kCollision || collided_) return Reaction::kContinue;
    collided_ = true;
    return Reaction::kReplan;
  }

  Verdict validate(const EpisodeRecord& r) const override {
    const auto hit = checks::frame_of(r, events::kCollision);
    if (!hit) return Verdict::reject("no collision");
    const auto replan = checks::frame_of(r, events::kReplan);
    if (!replan || *replan < *hit) return Verdict::reject("no replan after the collision");
    if (!checks::frame_of(r, events::kRecovered)) return Verdict::reject("replanned execution did not complete");
    const std::string why = checks::unplaced_reason(r, min_lift_, tolerance_);
    return why.empty() ? Verdict::accept() : Verdict::reject(why);
  }

  CurveRequest curve(const EpisodeRecord& r) const override {
    CurveRequest c;
    c.curve = "dip_recover";
    if (auto hit = checks::frame_of(r, events::kCollision)) {
      c.anchors["dip_start"] = *hit;
      int end = *hit + 1;
      for (const Event& e : r.events.all())
        if (e.type == events::kCollisionEnd && e.frame >= *hit) {
          end = std::max(e.frame, *hit + 1);
          break;
        }
      c.anchors["dip_end"] = end;
    }
    return c;
  }

 private:
  double lo_, hi_, depth_, min_lift_, tolerance_;
  bool collided_ = false, perturbed_ = false;
};

}  // namespace

DENSEREWARD_PLUGIN("recover", "0.1.0", RecoverMode)
