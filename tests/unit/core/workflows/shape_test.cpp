// The shape workflow (core/workflows/shape.h): a dataset's labels, as the oracle scores them,
// shaped by PPO's and DSRL's rules, checked row by row against the rules worked by hand; a bad rule
// and an output that cannot be written are refused with what is wrong.
#include "core/workflows/shape.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/common/errors.h"
#include "core/dataset/hdf5_writer.h"
#include "unit/support/synthetic_episode.h"

namespace densereward {
namespace {

namespace fs = std::filesystem;

std::string dataset(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "shape_" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  Hdf5ShardWriter w(dir + "/data_000.hdf5", "{}");
  w.write(0, testing::synthetic_episode("success", {0.0, 0.2, 0.6, 1.0}), "d");
  w.write(1, testing::synthetic_episode("collision", {0.0, 0.5, 0.2}), "d");
  return dir;
}

// The CSV's r_shaped column, row by row.
std::vector<double> shaped_column(const std::string& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "episode,failure_mode,step,r_sim,r_model,r_shaped");
  std::vector<double> out;
  while (std::getline(in, line)) out.push_back(std::stod(line.substr(line.rfind(',') + 1)));
  return out;
}

TEST(Shape, PpoAndDsrlRowsAreTheRulesAppliedToTheScores) {
  const std::string dir = dataset("rules");
  Context ctx({DR_PLUGIN_DIR}, {});
  ShapeOptions o;
  o.chunk = 2;
  o.max_steps = 4;  // beta = C / T_max = 0.5
  o.out = dir + "/ppo.csv";
  EXPECT_EQ(shape_rewards(ctx, dir, "oracle", o), 7);
  // Success (4 steps, chunks end at 1 and 3; r_sim 1 on the last): 0, 0.5 x 0.2, 0, 1 + 0.5 x 1.
  // Collision (3 steps, chunks end at 1 and 2): 0, 0.5 x 0.5, 0.5 x 0.2.
  const std::vector<double> ppo = shaped_column(o.out);
  const std::vector<double> want_ppo{0, 0.1, 0, 1.5, 0, 0.25, 0.1};
  ASSERT_EQ(ppo.size(), want_ppo.size());
  for (size_t i = 0; i < ppo.size(); ++i) EXPECT_NEAR(ppo[i], want_ppo[i], 1e-6) << "row " << i;
  o.rule = "dsrl";
  o.out = dir + "/dsrl.csv";
  EXPECT_EQ(shape_rewards(ctx, dir, "oracle", o), 7);
  // -1 + r_model, but the last step of the success its score alone.
  const std::vector<double> dsrl = shaped_column(o.out);
  const std::vector<double> want_dsrl{-1, -0.8, -0.4, 1.0, -1, -0.5, -0.8};
  ASSERT_EQ(dsrl.size(), want_dsrl.size());
  for (size_t i = 0; i < dsrl.size(); ++i) EXPECT_NEAR(dsrl[i], want_dsrl[i], 1e-6) << "row " << i;
}

TEST(Shape, ABadRuleOrAnUnwritableOutputIsNamed) {
  const std::string dir = dataset("bad");
  Context ctx({DR_PLUGIN_DIR}, {});
  ShapeOptions o;
  o.rule = "sac";
  o.out = dir + "/x.csv";
  try {
    (void)shape_rewards(ctx, dir, "oracle", o);
    ADD_FAILURE() << "rule 'sac' was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--rule must be ppo or dsrl, not 'sac'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(o.out));
  o.rule = "ppo";
  o.out = dir + "/no/such/dir/x.csv";
  try {
    (void)shape_rewards(ctx, dir, "oracle", o);
    ADD_FAILURE() << "an unwritable output was accepted";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find(o.out), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace densereward
