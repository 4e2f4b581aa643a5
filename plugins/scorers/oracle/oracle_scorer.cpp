// oracle: the dataset's own label of the frame, from privileged simulation data. The upper bound
// of any scorer, and a test of the evaluation code itself (its MAE must be 0).
#include "densereward/plugin.h"
#include "densereward/scorer.h"

#include <string>

namespace {

using namespace densereward;

class OracleScorer final : public Scorer {
 public:
  using Interface = Scorer;
  static constexpr const char* kName = "oracle";
  static constexpr const char* kDoc = "the frame's privileged label (upper bound; needs simulation data)";
  static ParamList declare_params() { return {}; }
  explicit OracleScorer(const Params&) {}
  [[nodiscard]] bool needs_images() const override { return false; }
  Result<double> score(const ScoreInput& in) override {
    if (in.privileged == nullptr)
      return Status::error("oracle needs privileged simulation data, which this caller does not give");
    // A label is a number in [0, 1]; anything else is damage, never passed on as a reward.
    const double label = in.privileged->reward_label;
    if (!(label >= 0.0 && label <= 1.0))
      return Status::error("the frame's label is " + std::to_string(label) + ", not a number in [0, 1] (damaged data)");
    return label;
  }
};

}  // namespace

DENSEREWARD_PLUGIN("oracle", "0.1.0", OracleScorer)
