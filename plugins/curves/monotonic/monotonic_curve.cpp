// monotonic: the success curve. The label follows the measured progress but never falls back
// (a momentary dip in measured progress, e.g. the object settling, is not a loss of progress),
// and when the task completed the curve is normalised so that the last frame is exactly 1.
#include <algorithm>
#include <cmath>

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
    std::vector<double> out(in.progress.size());
    double best = 0.0;
    for (size_t t = 0; t < in.progress.size(); ++t) {
      best = std::max(best, std::clamp(in.progress[t], 0.0, 1.0));
      out[t] = std::pow(best, exponent_);
    }
    if (in.task_completed && !out.empty() && out.back() > 0.0) {
      const double last = out.back();
      for (double& v : out) v /= last;
    }
    return out;
  }

 private:
  double exponent_;
};

}  // namespace

DENSEREWARD_PLUGIN("monotonic", "0.1.0", MonotonicCurve)
