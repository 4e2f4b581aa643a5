// follow: the label is the measured progress itself, frame by frame. Where the state regresses
// (the hand moves away from the object, a lifted object sinks) the label falls with it, so that
// actions that undo progress are labelled as worse: the curve of the exploration source, whose
// episodes wander, and what model-predictive control needs to tell a step towards the goal from a
// step away (the running maximum of `monotonic` labels both alike).
#include <algorithm>

#include "densereward/plugin.h"
#include "densereward/reward_curve.h"

namespace {

using namespace densereward;

class FollowCurve final : public RewardCurve {
 public:
  using Interface = RewardCurve;
  static constexpr const char* kName = "follow";
  static constexpr const char* kDoc = "the measured progress as it is (falls where the state regresses)";
  static ParamList declare_params() { return {}; }
  explicit FollowCurve(const Params&) {}

  Result<std::vector<double>> label(const CurveInput& in) const override {
    std::vector<double> out(in.progress.begin(), in.progress.end());
    for (double& v : out) v = std::clamp(v, 0.0, 1.0);
    return out;
  }
};

}  // namespace

DENSEREWARD_PLUGIN("follow", "0.1.0", FollowCurve)
