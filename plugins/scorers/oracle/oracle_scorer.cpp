// oracle: the dataset's own label of the frame, from privileged simulation data. The upper bound
// of any scorer, and a test of the evaluation code itself (its MAE must be 0).
#include "densereward/plugin.h"
#include "densereward/scorer.h"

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
    return in.privileged->reward_label;
  }
};

}  // namespace

DENSEREWARD_PLUGIN("oracle", "0.1.0", OracleScorer)
