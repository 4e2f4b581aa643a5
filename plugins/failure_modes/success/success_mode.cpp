// success: the unperturbed episode. It overrides no hook; its validity check is the paper's
// appendix B for successes: the gripper touched the object, lifted it above a minimum height
// after the grasp, and the object ends within a distance of the container.
#include <algorithm>

#include "densereward/episode_checks.h"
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
    const std::string why = checks::unplaced_reason(r, min_lift_, tolerance_);
    return why.empty() ? Verdict::accept() : Verdict::reject(why);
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
