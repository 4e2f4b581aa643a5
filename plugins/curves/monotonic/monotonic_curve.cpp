// monotonic: the success curve. The label follows the measured progress but never falls back
// (a momentary dip in measured progress, e.g. the object settling, is not a loss of progress),
// and when the task completed the curve is normalised so that the last frame is exactly 1.
#include <algorithm>
#include <cmath>

#include "densereward/curve_math.h"
#include "densereward/plugin.h"
#include "densereward/reward_curve.h"

namespace {

using namespace densereward;

class MonotonicCurve final : public RewardCurve {
 public:
  using Interface = RewardCurve;
  static constexpr const char* kName = "monotonic";
  static constexpr const char* kDoc =
      "running maximum of measured progress; ends at 1 when the task completed";
  static ParamList declare_params() {
    return {param_double("exponent", 1.0, 0.1, 10.0,
                         "shape exponent applied to progress (1 = linear in progress)")};
  }
  explicit MonotonicCurve(const Params& p) : exponent_(p.get_double("exponent")) {}

  Result<std::vector<double>> label(const CurveInput& in) const override {
    std::vector<double> out = curve_math::success_curve(in.progress, in.task_completed);
    for (double& v : out) v = std::pow(v, exponent_);
    return out;
  }

 private:
  double exponent_;
};

}  // namespace

DENSEREWARD_PLUGIN("monotonic", "0.1.0", MonotonicCurve)
