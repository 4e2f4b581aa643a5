// The ablation tables: the paper's shapes (failure data, history frames) with the product's
// numbers beside the paper's, and the cross-source table with the in-source column first.
#include "core/workflows/ablation.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace densereward {
namespace {

EvalReport report(const std::string& scorer, const std::string& source, double all, double collision) {
  EvalReport r;
  r.scorer = scorer;
  r.mae["all"] = {{"all", all}, {"collision", collision}};
  r.mae[source] = r.mae["all"];
  r.frames["all"]["all"] = r.frames[source]["all"] = 100;
  r.voc = 0.9;
  return r;
}

AblationRun run(const std::string& name, int history, bool failures, std::map<std::string, double> mae) {
  AblationRun r;
  r.name = name;
  r.history = history;
  r.failures = failures;
  r.data.train_episodes = failures ? 108 : 18;
  r.training.epochs_done = 3;
  r.training.best_epoch = 2;
  r.training.epoch_loss = {0.05, 0.03, 0.02};
  r.training.epoch_val_mae = {0.2, 0.1, 0.15};
  for (const auto& [src, v] : mae) r.tests[src] = report("learned", src, v, v / 2);
  return r;
}

TEST(Ablation, TablesHaveThePapersShapesAndTheProductsNumbers) {
  Ablation a;
  a.train_dataset = "out/ablate/data/train_mujoco";
  a.train_source = "mujoco";
  a.test_sources = {"mujoco", "bullet"};
  a.test_datasets = {{"mujoco", "out/ablate/data/test_mujoco"}, {"bullet", "out/ablate/data/test_bullet"}};
  a.runs = {run("h0", 0, true, {{"mujoco", 0.13}}), run("h1", 1, true, {{"mujoco", 0.12}}),
            run("h2", 2, true, {{"mujoco", 0.11}, {"bullet", 0.16}}), run("h3", 3, true, {{"mujoco", 0.115}}),
            run("h2_success_only", 2, false, {{"mujoco", 0.19}}), run("h2_size_matched", 2, true, {{"mujoco", 0.15}})};
  a.runs.back().per_mode = 3;
  a.runs.back().data.train_episodes = 16;
  a.baselines["time_linear"] = {{"mujoco", report("time_linear", "mujoco", 0.2, 0.4)},
                                {"bullet", report("time_linear", "bullet", 0.21, 0.41)}};
  // The same two scenes on both engines (seeds 1 and 2), 10 frames each: Bullet errs 0.05 more on each.
  for (const auto& [src, base] : {std::pair<std::string, double>{"mujoco", 0.10}, {"bullet", 0.15}})
    for (std::uint64_t seed : {1, 2}) {
      EpisodeScore e;
      e.seed = seed;
      e.mode = "success";
      e.source = src;
      e.predicted.assign(10, 0.5);
      e.labels.assign(10, 0.5);
      e.mae = base + 0.02 * static_cast<double>(seed);
      a.runs[2].tests[src].episodes.push_back(e);
    }
  EXPECT_DOUBLE_EQ(ablation_mae(a.runs[2], "bullet"), 0.16);
  EXPECT_DOUBLE_EQ(ablation_mae(a.runs[2], "mujoco", "collision"), 0.055);
  EXPECT_DOUBLE_EQ(ablation_mae(a.runs[0], "bullet"), -1);
  const std::string md = ablation_markdown(a);
  // Failure data: without first, then with, each beside the paper's figure.
  const auto without = md.find("| ✗ (success only) | 18 | 0.1900 | 0.1312 | 0.095 |");
  const auto with = md.find("| ✓ | 108 | 0.1100 | 0.0809 | 0.055 |");
  const auto matched = md.find("| ✓, as few episodes (3 per mode) | 16 | 0.1500 | – | 0.075 |");
  EXPECT_NE(without, std::string::npos) << md;
  EXPECT_NE(with, std::string::npos) << md;
  EXPECT_NE(matched, std::string::npos) << md;
  EXPECT_LT(without, matched);
  EXPECT_LT(matched, with);

  // History frames 0..3 in columns, the paper's row below.
  EXPECT_NE(md.find("| # History Frames | 0 | 1 | 2 | 3 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| MAE (this product) | 0.1300 | 0.1200 | 0.1100 | 0.1150 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| MAE (paper) | 0.096 | 0.088 | 0.081 | 0.086 |"), std::string::npos) << md;
  // Cross-source: the in-source column first; baselines need no training.
  EXPECT_NE(md.find("| scorer, trained on | mujoco (in-source) | bullet |"), std::string::npos) << md;
  EXPECT_NE(md.find("| learned (H=2), mujoco | 0.1100 | 0.1600 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| time_linear (no training) | 0.2000 | 0.2100 |"), std::string::npos) << md;
  // Paired over the scenes both hold, and the episodes behind each test set.
  EXPECT_NE(md.find("- bullet - mujoco: seed 0 +0.050 [0.050, 0.050] (2 pairs);"), std::string::npos) << md;
  EXPECT_NE(md.find("Episodes per mode in each test set: mujoco (success 2); bullet (success 2);"), std::string::npos)
      << md;
  // The eval table holds the learned rows under one name, and the baselines.
  EXPECT_NE(md.find("| learned (H=2, trainer seed 0) | bullet | 0.160"), std::string::npos) << md;
  EXPECT_NE(md.find("| time_linear | mujoco | 0.200"), std::string::npos) << md;
  // Training runs: the best epoch and its validation MAE.
  EXPECT_NE(md.find("| h0 | 0 | all | 108 | 0 | 0 | 3 | 2 | 0.02000 | 0.1000 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| h2_size_matched | 2 | all, 3 per mode | 16 |"), std::string::npos) << md;
  const nlohmann::json js = nlohmann::json::parse(ablation_json(a));
  bool found = false;
  for (const auto& run : js.at("runs"))
    if (run.at("name") == "h2") {
      found = true;
      EXPECT_DOUBLE_EQ(run.at("mae").at("bullet").at("all").get<double>(), 0.16) << run;
      EXPECT_EQ(run.at("paired_with_in_source").at("bullet").at("pairs").get<int>(), 2) << run;
      EXPECT_NEAR(run.at("paired_with_in_source").at("bullet").at("difference").get<double>(), 0.05, 1e-9) << run;
    }
  EXPECT_TRUE(found) << js;
}

// A row trained with several trainer seeds: the mean and the sample standard deviation.
TEST(Ablation, RowsOfSeveralTrainerSeedsGiveTheMeanAndTheSpread) {
  Ablation a;
  a.train_source = "mujoco";
  a.test_sources = {"mujoco"};
  a.test_datasets = {{"mujoco", "test"}};
  for (std::uint64_t seed : {0, 1, 2}) {
    a.runs.push_back(run("h2_seed" + std::to_string(seed), 2, true, {{"mujoco", 0.10 + 0.01 * static_cast<double>(seed)}}));
    a.runs.back().seed = seed;
  }
  const std::string md = ablation_markdown(a);
  EXPECT_NE(md.find("| ✓ | 108 | 0.1100 ± 0.0100 | 0.0809 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| learned (H=2), mujoco | 0.1100 ± 0.0100 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| MAE (this product) | 0.1100 ± 0.0100 |"), std::string::npos) << md;
}

}  // namespace
}  // namespace densereward
