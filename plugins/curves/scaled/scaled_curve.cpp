// scaled: the success curve times a factor. Used by `smooth`: the task completes, but an
// inefficient, jittery execution earns less than a precise one. The factor comes from the mode
// (value "scale", e.g. growing penalty with the noise) or from this curve's own parameter.
#include "densereward/curve_math.h"
#include "densereward/plugin.h"
#include "densereward/reward_curve.h"

namespace {

using namespace densereward;

class ScaledCurve final : public RewardCurve {
 public:
  using Interface = RewardCurve;
  static constexpr const char* kName = "scaled";
  static constexpr const char* kDoc = "the success curve times a factor (the mode's 'scale' when it gives one)";
  static ParamList declare_params() {
    return {param_double("factor", 0.8, 0.0, 1.0, "scale used when the mode gives none")};
  }
  explicit ScaledCurve(const Params& p) : factor_(p.get_double("factor")) {}

  Result<std::vector<double>> label(const CurveInput& in) const override {
    const auto it = in.values.find("scale");
    const double scale = it == in.values.end() ? factor_ : std::clamp(it->second, 0.0, 1.0);
    std::vector<double> out = curve_math::success_curve(in.progress, in.task_completed);
    for (double& v : out) v *= scale;
    return out;
  }

 private:
  double factor_;
};

}  // namespace

DENSEREWARD_PLUGIN("scaled", "0.1.0", ScaledCurve)
