// smoothstep: an example reward curve written outside the DenseReward source tree.
// It maps the running maximum of measured progress p through the smoothstep 3p^2 - 2p^3,
// applied `sharpness` times, so the reward moves slowly at the start and the end of a task.
#include <algorithm>

#include <densereward/curve_math.h>
#include <densereward/plugin.h>
#include <densereward/reward_curve.h>

namespace {

using namespace densereward;

class SmoothstepCurve final : public RewardCurve {
 public:
  using Interface = RewardCurve;
  static constexpr const char* kName = "smoothstep";
  static constexpr const char* kDoc = "progress eased by a smoothstep (example out-of-tree plugin)";
  static ParamList declare_params() {
    return {param_int("sharpness", 1, 1, 5, "how many times the smoothstep is applied")};
  }
  explicit SmoothstepCurve(const Params& p) : sharpness_(static_cast<int>(p.get_int("sharpness"))) {}

  Result<std::vector<double>> label(const CurveInput& in) const override {
    std::vector<double> out = curve_math::running_max(in.progress);
    for (double& v : out)
      for (int i = 0; i < sharpness_; ++i) v = v * v * (3.0 - 2.0 * v);
    return out;
  }

 private:
  int sharpness_;
};

}  // namespace

DENSEREWARD_PLUGIN("smoothstep", "1.0.0", SmoothstepCurve)
