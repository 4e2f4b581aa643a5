// The workflows' Context (core/workflows/context.h): a scorer or trainer made from `--set
// scorer.KEY` overrides, checked like a config block, with the override named in errors.
#include "core/workflows/context.h"

#include <gtest/gtest.h>

#include "core/common/errors.h"

namespace densereward {
namespace {

TEST(Context, MakesAScorerWithItsKeysAndNamesABadOne) {
  Context ctx({DR_PLUGIN_DIR}, {"scorer.value=0.25"});
  auto constant = ctx.make_scorer("constant");
  ScoreInput in;
  ASSERT_TRUE(constant->score(in).is_ok());
  EXPECT_DOUBLE_EQ(*constant->score(in), 0.25);
  Context bad({DR_PLUGIN_DIR}, {"scorer.valeu=0.25"});
  try {
    (void)bad.make_scorer("constant");
    ADD_FAILURE() << "a misspelt key was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--set scorer.valeu=0.25: unknown key 'valeu'", 0), 0u) << e.what();
  }
  // With several scorers a key goes to those that declare it; one none declares is refused.
  EXPECT_NO_THROW((void)ctx.make_scorer("time_linear", {"constant", "time_linear"}));
  Context nobody({DR_PLUGIN_DIR}, {"scorer.nothing=1"});
  EXPECT_THROW((void)nobody.make_scorer("constant", {"constant", "time_linear"}), ConfigError);
  EXPECT_THROW(Context({}, {"no equals sign"}), ConfigError);
}

}  // namespace
}  // namespace densereward
