// miss: the grasp target is raised along the approach axis, so the gripper closes in the air
// above the object. The episode ends a second after the missed grasp. Valid only when the object
// stayed nearly where it was, in position and orientation. Default curve: mountain, peaking at
// the failed grasp.
#include <random>

#include "densereward/episode_checks.h"
#include "densereward/failure_mode.h"
#include "densereward/plugin.h"

namespace {

using namespace densereward;

class MissMode final : public FailureMode {
 public:
  using Interface = FailureMode;
  static constexpr const char* kName = "miss";
  static constexpr const char* kDoc = "offset the grasp target so the gripper closes in the air";
  static ParamList declare_params() {
    return {param_double("offset_min", 0.06, 0.0, 0.5, "least offset of the grasp target away from the object (m)"),
            param_double("offset_max", 0.10, 0.0, 0.5, "greatest offset (m)"),
            param_double("max_displacement", 0.01, 0.0, 0.5, "validity: the object may move at most this (m)"),
            param_double("max_rotation", 0.1, 0.0, 3.2, "validity: the object may turn at most this (rad)")};
  }
  explicit MissMode(const Params& p)
      : lo_(p.get_double("offset_min")), hi_(p.get_double("offset_max")), max_move_(p.get_double("max_displacement")),
        max_turn_(p.get_double("max_rotation")) {
    if (lo_ > hi_) throw std::invalid_argument("offset_min must not exceed offset_max");
  }

  void on_grasp_selected(EpisodeContext& ctx, GraspCandidate& g) override {
    const double d = std::uniform_real_distribution<double>(lo_, hi_)(*ctx.rng);
    g.pose.translation() -= d * g.pose.linear().col(2);  // back along the approach: above the object
  }

  Reaction on_event(EpisodeContext&, const Event& e) override {
    return e.type == events::kMissedGrasp ? Reaction::kEnd : Reaction::kContinue;
  }

  Verdict validate(const EpisodeRecord& r) const override {
    if (!checks::frame_of(r, events::kMissedGrasp)) return Verdict::reject("gripper closed on the object");
    if (checks::displacement(r) > max_move_) return Verdict::reject("object moved");
    if (checks::rotation(r) > max_turn_) return Verdict::reject("object turned");
    return Verdict::accept();
  }

  CurveRequest curve(const EpisodeRecord& r) const override {
    return CurveRequest::at_event("mountain", r.events, events::kMissedGrasp);
  }

 private:
  double lo_, hi_, max_move_, max_turn_;
};

}  // namespace

DENSEREWARD_PLUGIN("miss", "0.1.0", MissMode)
