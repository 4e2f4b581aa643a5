// The ablate: section (core/training/ablation_options.h): its defaults, and the lists it cannot do
// without.
#include "core/training/ablation_options.h"

#include <gtest/gtest.h>

#include "core/config/param_values.h"

namespace densereward {
namespace {

Params defaults() {
  Params p;
  for (const ParamSpec& s : ablate_table().params()) {
    ParamValue v;
    std::string why;
    EXPECT_TRUE(default_param_value(s, v, why)) << s.name << ": " << why;
    p.set(s.name, v);
  }
  return p;
}

TEST(AblateOptions, TheDefaultsAreTheStructsAndReadBack) {
  const AblateOptions o = ablate_options(defaults());
  const AblateOptions d;
  EXPECT_EQ(o.test_configs, d.test_configs);
  EXPECT_EQ(o.test_seed, 100001u);
  EXPECT_EQ(o.trainer_seeds, d.trainer_seeds);
  EXPECT_EQ(o.baselines, d.baselines);
  EXPECT_EQ(ablate_table().json(o)["seed"], 1);
}

TEST(AblateOptions, EmptyListsAreRefusedNamingTheirKey) {
  for (const char* key : {"test_configs", "test_episodes_per_mode", "trainer_seeds"}) {
    Params p = defaults();
    if (std::string(key) == "test_configs") p.set(key, std::vector<std::string>{});
    else p.set(key, std::vector<double>{});
    try {
      (void)ablate_options(p);
      ADD_FAILURE() << key << " empty was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("ablate.") + key + " is empty"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace densereward
