// success: the unperturbed episode. It overrides no hook; its validity check is the paper's
// appendix B for successes: the gripper touched the object, lifted it above a minimum height
// after the grasp, and the object ends within a distance of the container.
#include <algorithm>

#include "densereward/failure_mode.h"
#include "densereward/plugin.h"

namespace {

using namespace densereward;

class SuccessMode final : public FailureMode {
 public:
  using Interface = FailureMode;
  static constexpr const char* kName = "success";
  static constexpr const char* kDoc = "no perturbation; the object must be lifted and placed";
  static ParamList declare_params() {
    return {param_double("min_lift_height", 0.05, 0.0, 1.0,
                         "metres the object must rise above its start after the grasp"),
            param_double("place_tolerance", 0.08, 0.0, 1.0,
                         "largest horizontal distance, metres, from the container centre at the end")};
  }
  explicit SuccessMode(const Params& p)
      : min_lift_(p.get_double("min_lift_height")), tolerance_(p.get_double("place_tolerance")) {}

  Verdict validate(const EpisodeRecord& r) const override {
    if (r.frames.empty()) return Verdict::reject("empty episode");
    const auto contact = r.events.first(events::kContact);
    if (!contact) return Verdict::reject("no gripper-object contact");
    const double start_z = r.object_initial_pose.translation().z();
    double top = -1e9;
    for (size_t t = static_cast<size_t>(std::max(contact->frame, 0)); t < r.frames.size(); ++t)
      top = std::max(top, r.frames[t].object_pose.translation().z());
    if (top - start_z < min_lift_) return Verdict::reject("object not lifted");
    const Vec3 end = r.frames.back().object_pose.translation();
    const Vec3 goal = r.container_pose.translation();
    if ((end - goal).head<2>().norm() > tolerance_) return Verdict::reject("object not in container");
    return Verdict::accept();
  }

  CurveRequest curve(const EpisodeRecord&) const override {
    CurveRequest c;
    c.curve = "monotonic";
    return c;
  }

 private:
  double min_lift_, tolerance_;
};

}  // namespace

DENSEREWARD_PLUGIN("success", "0.1.0", SuccessMode)
