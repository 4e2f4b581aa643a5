// collision: the descent to the grasp is planned with collision avoidance off, to a target pushed
// sideways and below the table top, so the hand strikes the object and the table. The episode
// ends a second after the first collision. Valid only when the object was displaced or the scene
// was hit, and the object was not lifted. Default curve: mountain, peaking at the collision.
#include <random>

#include "densereward/episode_checks.h"
#include "densereward/failure_mode.h"
#include "densereward/plugin.h"

namespace {

using namespace densereward;

class CollisionMode final : public FailureMode {
 public:
  using Interface = FailureMode;
  static constexpr const char* kName = "collision";
  static constexpr const char* kDoc = "descend with collision avoidance off into the object and the table";
  static ParamList declare_params() {
    return {param_double("depth_min", 0.0, 0.0, 0.1, "least depth of the TCP target below the table top (m)"),
            param_double("depth_max", 0.02, 0.0, 0.1, "greatest depth of the TCP target below the table top (m)"),
            param_double("lateral_min", 0.02, 0.0, 0.2, "least sideways offset of the target along the closing axis (m)"),
            param_double("lateral_max", 0.05, 0.0, 0.2, "largest sideways offset of the target along the closing axis (m)"),
            param_double("max_lift", 0.03, 0.0, 0.5, "validity: the object must not rise more than this (m)"),
            param_double("min_displacement", 0.005, 0.0, 0.5, "validity: movement that counts as displaced (m)")};
  }
  explicit CollisionMode(const Params& p)
      : depth_min_(p.get_double("depth_min")), depth_max_(p.get_double("depth_max")),
        lateral_min_(p.get_double("lateral_min")), lateral_(p.get_double("lateral_max")), max_lift_(p.get_double("max_lift")),
        min_move_(p.get_double("min_displacement")) {
    if (depth_min_ > depth_max_) throw std::invalid_argument("depth_min must not exceed depth_max");
    if (lateral_min_ > lateral_) throw std::invalid_argument("lateral_min must not exceed lateral_max");
  }

  void on_grasp_selected(EpisodeContext&, GraspCandidate& g) override { grasp_ = g.pose; }

  void on_plan_request(EpisodeContext& ctx, Segment s, PlanRequest& r) override {
    if (s != Segment::kDescend || ctx.scene == nullptr) return;
    r.avoid_collisions = false;
    Pose target = grasp_;
    const double depth = std::uniform_real_distribution<double>(depth_min_, depth_max_)(*ctx.rng);
    // One finger lands beside the object, on the table; the other strikes the object.
    const double side = std::uniform_real_distribution<double>(lateral_min_, lateral_)(*ctx.rng) *
                        (std::bernoulli_distribution(0.5)(*ctx.rng) ? 1.0 : -1.0);
    target.translation() += side * grasp_.linear().col(1);
    target.translation().z() = ctx.table_height - depth;
    if (Result<VecX> q = ctx.scene->solve_ik(target, r.goal)) r.goal = *q;
  }

  Reaction on_event(EpisodeContext&, const Event& e) override {
    return e.type == events::kCollision ? Reaction::kEnd : Reaction::kContinue;
  }

  Verdict validate(const EpisodeRecord& r) const override {
    const auto hit = checks::frame_of(r, events::kCollision);
    if (!hit) return Verdict::reject("no collision");
    if (checks::max_rise(r) > max_lift_) return Verdict::reject("object lifted");
    bool scene_hit = false;
    for (const FrameRecord& f : r.frames) scene_hit = scene_hit || f.robot_scene_contact;
    const bool displaced = checks::displacement(r) > min_move_ || checks::rotation(r) > 0.1;
    if (!scene_hit && !displaced) return Verdict::reject("nothing was hit");
    (void)hit;
    return Verdict::accept();
  }

  CurveRequest curve(const EpisodeRecord& r) const override {
    return CurveRequest::at_event("mountain", r.events, events::kCollision);
  }

 private:
  double depth_min_, depth_max_, lateral_min_, lateral_, max_lift_, min_move_;
  Pose grasp_ = Pose::Identity();
};

}  // namespace

DENSEREWARD_PLUGIN("collision", "0.1.0", CollisionMode)
