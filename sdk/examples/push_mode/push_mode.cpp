// push: a failure mode written outside the DenseReward source tree that moves the hand somewhere
// new. It drives the arm itself (FailureMode::drives_arm): the open hand goes above a point behind
// the object (on the far side from the container), down to the object's middle, and sweeps it
// across the table towards the container, never closing. The object is moved, never grasped: a
// shortcut the label must not pay for (densereward/label.h), and data that shows whether it does.
// Validity: the object was pushed at least `min_push` and never lifted. Curve: `follow`, the
// tracker's progress as it is.
#include <densereward/sdk.h>

#include <cmath>
#include <vector>

namespace {

using namespace densereward;

class PushMode final : public FailureMode {
 public:
  using Interface = FailureMode;
  static constexpr const char* kName = "push";
  static constexpr const char* kDoc = "the open hand sweeps the object towards the container (example out-of-tree mode)";
  static ParamList declare_params() {
    return {param_double("step", 0.03, 0.005, 0.1, "TCP travel per action (m)"),
            param_int("max_actions", 60, 1, 1000, "actions before the episode ends"),
            param_double("min_push", 0.04, 0.0, 1.0, "validity: the object moves at least this far (m)")};
  }
  explicit PushMode(const Params& p)
      : step_(p.get_double("step")), max_actions_(static_cast<int>(p.get_int("max_actions"))),
        min_push_(p.get_double("min_push")) {}

  [[nodiscard]] bool drives_arm() const override { return true; }

  // The route of this episode, from the geometry the context gives: behind the object far enough
  // for an open finger to clear it, up high, then down to its middle, then to the container's centre.
  void on_episode_start(EpisodeContext& ctx) override {
    const Vec3 object = ctx.object_pose.translation();
    const Vec3 container = ctx.container_pose * ctx.container_centre;
    Vec3 towards = container - object;
    towards.z() = 0;
    towards.normalize();
    const double clear = 0.5 * (ctx.object_size.head<2>().maxCoeff() + ctx.gripper.max_opening) + ctx.gripper.finger_width;
    const Vec3 behind = object - clear * towards;
    route_ = {behind + Vec3(0, 0, 0.15), behind, Vec3(container.x(), container.y(), object.z())};
    next_ = 0;
    actions_ = 0;
  }

  // One step of at most `step` towards the next point of the route; the episode ends at its end.
  std::optional<ArmAction> next_action(EpisodeContext& ctx) override {
    while (next_ < route_.size() && (route_[next_] - ctx.ee_pose.translation()).norm() < 0.005) ++next_;
    if (next_ == route_.size() || actions_++ >= max_actions_) return std::nullopt;
    Vec3 move = route_[next_] - ctx.ee_pose.translation();
    if (move.norm() > step_) move *= step_ / move.norm();
    return ArmAction{move, false, 0.2};
  }

  [[nodiscard]] Verdict validate(const EpisodeRecord& r) const override {
    if (checks::max_rise(r) > 0.02) return Verdict::reject("object lifted");
    const double moved = (r.frames.back().object_pose.translation() - r.object_initial_pose.translation()).head<2>().norm();
    if (moved < min_push_) return Verdict::reject("object not pushed");
    return Verdict::accept();
  }
  [[nodiscard]] CurveRequest curve(const EpisodeRecord&) const override { return {"follow", {}, {}}; }

 private:
  double step_;
  int max_actions_;
  double min_push_;
  std::vector<Vec3> route_;
  size_t next_ = 0;
  int actions_ = 0;
};

}  // namespace

DENSEREWARD_PLUGIN("push", "1.0.0", PushMode)
