// Evaluation metrics against hand-computed values on a tiny synthetic dataset; the oracle's MAE
// is 0; failures are counted, not scored as zero; the ms-swift export's exact shape.
#include "core/evaluation/evaluator.h"
#include "core/common/errors.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "core/dataset/hdf5_writer.h"
#include "core/dataset/swift_export.h"
#include "core/evaluation/knn_reference.h"
#include "core/plugin_loader/plugin_registry.h"
#include "unit/support/synthetic_episode.h"

namespace densereward {
namespace {

namespace fs = std::filesystem;

EpisodeResult synthetic(const std::string& mode, const std::vector<double>& labels) {
  return testing::synthetic_episode(mode, labels);
}

// One directory per test: ctest runs the tests of this binary in parallel processes.
std::string tiny_dataset() {
  const std::string dir = ::testing::TempDir() + "eval_tiny_" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  Hdf5ShardWriter w(dir + "/data_000.hdf5", "{}");
  w.write(0, synthetic("success", {0.0, 0.2, 0.6, 1.0}), "d");
  w.write(1, synthetic("collision", {0.0, 0.5, 0.2}), "d");
  return dir;
}

PluginPtr<Scorer> scorer(PluginRegistry& reg, const std::string& name, double value = 0.5) {
  const FactoryInfo& f = reg.resolve("scorer", name);
  Params p;
  if (name == "constant") p.set("value", value);
  return reg.create<Scorer>(f, p);
}

TEST(Evaluator, MaePerModeAndVocMatchHandComputation) {
  const std::string dir = tiny_dataset();
  DatasetReader data(dir);
  ASSERT_EQ(data.episodes().size(), 2u);
  PluginRegistry reg({DR_PLUGIN_DIR});
  auto constant = scorer(reg, "constant", 0.5);
  const EvalReport r = evaluate(data, *constant, "constant", EvalOptions{});
  EXPECT_NEAR(r.mae.at("mujoco").at("success"), (0.5 + 0.3 + 0.1 + 0.5) / 4, 1e-6);
  EXPECT_NEAR(r.mae.at("mujoco").at("collision"), (0.5 + 0.0 + 0.3) / 3, 1e-6);
  EXPECT_NEAR(r.mae.at("all").at("all"), (1.4 + 0.8) / 7, 1e-6);
  EXPECT_TRUE(std::isnan(r.voc));      // constant predictions carry no order: n/a, not 0
  EXPECT_TRUE(std::isnan(r.pearson));  // nor a correlation with the labels
  EXPECT_EQ(r.voc_episodes, 0);
  EXPECT_NE(eval_markdown(r).find("| constant | mujoco | 0.314 | 0.267 | 0.350 | n/a | 7 | 0 | 100.0% |"),
            std::string::npos) << eval_markdown(r);
  auto oracle = scorer(reg, "oracle");
  const EvalReport o = evaluate(data, *oracle, "oracle", EvalOptions{});
  EXPECT_NEAR(o.mae.at("all").at("all"), 0.0, 1e-7);
  EXPECT_NEAR(o.voc, 1.0, 1e-12);
  auto linear = scorer(reg, "time_linear");
  const EvalReport l = evaluate(data, *linear, "time_linear", EvalOptions{});
  EXPECT_NEAR(l.mae.at("mujoco").at("success"), (0 + std::abs(1.0 / 3 - 0.2) + std::abs(2.0 / 3 - 0.6) + 0) / 4, 1e-6);
  const std::string md = eval_markdown(l);
  EXPECT_NE(md.find("| scorer | source | overall | collision | success | VOC |"), std::string::npos) << md;
}

TEST(Evaluator, FailuresAreCountedAndLeftOutOfTheMae) {
  DatasetReader data(tiny_dataset());
  PluginRegistry reg({DR_PLUGIN_DIR, DR_FIXTURE_SCORER_DIR});
  auto flaky = scorer(reg, "flaky");
  const EvalReport r = evaluate(data, *flaky, "flaky", EvalOptions{});
  EXPECT_EQ(r.errors, 2 + 1);  // frames 1 and 3 of the first episode, frame 1 of the second
  // Even frames only: success {0, 0.6} and collision {0, 0.2} against 0.5.
  EXPECT_NEAR(r.mae.at("mujoco").at("success"), (0.5 + 0.1) / 2, 1e-6);
  EXPECT_NEAR(r.mae.at("mujoco").at("collision"), (0.5 + 0.3) / 2, 1e-6);
  EXPECT_NE(eval_markdown(r).find("3 frames were not scored"), std::string::npos);
  EXPECT_NE(eval_markdown(r).find(" | 4 | 3 | 57.1% |"), std::string::npos) << eval_markdown(r);
  EXPECT_TRUE(std::isnan(r.episodes[0].predicted[1]));
}

TEST(Evaluator, AMetricOverNoFramesIsNotAZero) {
  DatasetReader data(tiny_dataset());
  PluginRegistry reg({DR_PLUGIN_DIR, DR_FIXTURE_SCORER_DIR});
  Params p;
  p.set("every_frame", true);
  auto failing = reg.create<Scorer>(reg.resolve("scorer", "flaky"), p);
  const EvalReport r = evaluate(data, *failing, "flaky", EvalOptions{});
  EXPECT_EQ(r.errors, 4 + 3);
  EXPECT_TRUE(std::isnan(r.mae.at("all").at("all")));
  EXPECT_TRUE(std::isnan(r.mae.at("mujoco").at("collision")));
  EXPECT_TRUE(std::isnan(r.voc));
  EXPECT_TRUE(std::isnan(r.pearson));
  const std::string md = eval_markdown(r);
  EXPECT_NE(md.find("| flaky | mujoco | n/a | n/a | n/a | n/a | 0 | 7 | 0.0% |"), std::string::npos) << md;
  EXPECT_EQ(md.find("0.000"), std::string::npos) << md;
  const nlohmann::json j = nlohmann::json::parse(eval_json(r));
  EXPECT_TRUE(j["mae"]["all"]["all"].is_null()) << j.dump();
  EXPECT_TRUE(j["voc"].is_null());
  EXPECT_TRUE(j["episodes"][0]["mae"].is_null());
  EXPECT_NE(eval_csv(r).find(",4,n/a,n/a,n/a"), std::string::npos) << eval_csv(r);
}

// Every MAE cell and the VOC come with a 95% bootstrap interval over episodes, and the overall MAE
// also without the exploration source. With two episodes of as many frames a resample's MAE is one
// episode's (a quarter of the draws each) or their mean, so the interval is exactly [one, other];
// a cell of one episode has no interval.
TEST(Evaluator, IntervalsOverEpisodesAndTheMaeWithoutExploration) {
  const std::string dir = ::testing::TempDir() + "eval_intervals";
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    Hdf5ShardWriter w(dir + "/data_000.hdf5", "{}");
    w.write(0, synthetic("success", {0.0, 0.2, 0.6, 1.0}), "d");  // against 0.5: MAE 0.35
    w.write(1, synthetic("success", {0.5, 0.5, 0.5, 0.5}), "d");  // 0
    w.write(2, synthetic("explore", {0.1, 0.1, 0.1, 0.1}), "d");  // 0.4
    w.write(3, synthetic("collision", {0.0, 0.5, 0.2}), "d");     // 0.8 / 3
  }
  DatasetReader data(dir);
  PluginRegistry reg({DR_PLUGIN_DIR});
  auto constant = scorer(reg, "constant", 0.5);
  const EvalReport r = evaluate(data, *constant, "constant", EvalOptions{});
  const Interval success = r.mae_interval.at("mujoco").at("success");
  EXPECT_NEAR(success.low, 0.0, 1e-6);
  EXPECT_NEAR(success.high, 0.35, 1e-6);
  EXPECT_FALSE(r.mae_interval.at("mujoco").at("explore").measured()) << "one episode: no interval";
  const Interval all = r.mae_interval.at("all").at("all");
  EXPECT_LT(all.low, r.mae.at("all").at("all"));
  EXPECT_GT(all.high, r.mae.at("all").at("all"));
  EXPECT_GE(all.low, 0.0);
  EXPECT_LE(all.high, 0.4);
  EXPECT_NEAR(r.mae.at("all").at("all"), (1.4 + 0 + 1.6 + 0.8) / 15, 1e-6);
  EXPECT_NEAR(r.mae_without_explore.at("mujoco"), (1.4 + 0 + 0.8) / 11, 1e-6);
  EXPECT_TRUE(r.mae_without_explore_interval.at("mujoco").measured());
  const std::string md = eval_markdown(r);
  EXPECT_NE(md.find("| source | overall | without explore | collision | explore | success | VOC |"), std::string::npos) << md;
  EXPECT_NE(md.find("| n/a | [0.000, 0.350] | n/a |"), std::string::npos) << md;
  const nlohmann::json j = nlohmann::json::parse(eval_json(r));
  EXPECT_NEAR(j["mae_interval"]["mujoco"]["success"][1].get<double>(), 0.35, 1e-6);
  EXPECT_TRUE(j["mae_interval"]["mujoco"]["explore"][0].is_null());
  EXPECT_NEAR(j["mae_without_explore"]["mujoco"].get<double>(), 0.2, 1e-6);
  EXPECT_TRUE(j["voc_interval"][0].is_null()) << "constant predictions: no VOC, no interval";
  // Rising predictions on both success episodes: VOC 1 on each, an interval of [1, 1].
  auto linear = scorer(reg, "time_linear");
  const EvalReport l = evaluate(data, *linear, "time_linear", EvalOptions{});
  EXPECT_DOUBLE_EQ(l.voc_interval.low, 1.0);
  EXPECT_DOUBLE_EQ(l.voc_interval.high, 1.0);
  // Without exploration episodes there is no such column.
  auto oracle = scorer(reg, "oracle");
  const EvalReport tiny = evaluate(DatasetReader(tiny_dataset()), *oracle, "oracle", EvalOptions{});
  EXPECT_TRUE(tiny.mae_without_explore.empty());
  EXPECT_EQ(eval_markdown(tiny).find("without explore"), std::string::npos);
}

// The same scenes on two engines: episodes pair by seed and mode, and the difference of the two
// MAEs over the pairs comes with a bootstrap interval; an episode without its pair is left out.
TEST(Evaluator, PairedDifferenceOverTheSameScenes) {
  const std::string dir = ::testing::TempDir() + "eval_paired";
  fs::remove_all(dir);
  auto write = [&](const std::string& name, const std::string& source, const std::vector<std::vector<double>>& labels,
                   const std::vector<std::uint64_t>& seeds) {
    fs::create_directories(dir + "/" + name);
    Hdf5ShardWriter w(dir + "/" + name + "/data_000.hdf5", "{}");
    for (size_t i = 0; i < labels.size(); ++i) {
      EpisodeResult e = synthetic("success", labels[i]);
      e.record.source = source;
      e.record.seed = seeds[i];
      w.write(static_cast<int>(i), e, "d");
    }
  };
  // Against a constant 0.5: MuJoCo's episodes err 0.1 and 0.3; Bullet's, on the same scenes, 0.2
  // and 0.4, and one more scene (seed 9) MuJoCo does not have.
  write("mujoco", "mujoco", {{0.4, 0.6}, {0.2, 0.8}}, {5, 7});
  write("bullet", "bullet", {{0.3, 0.7}, {0.1, 0.9}, {0.5, 0.5}}, {5, 7, 9});
  PluginRegistry reg({DR_PLUGIN_DIR});
  auto constant = scorer(reg, "constant", 0.5);
  const EvalReport a = evaluate(DatasetReader(dir + "/mujoco"), *constant, "constant", EvalOptions{});
  const EvalReport b = evaluate(DatasetReader(dir + "/bullet"), *constant, "constant", EvalOptions{});
  ASSERT_EQ(a.episodes.size(), 2u);
  EXPECT_EQ(a.episodes[1].seed, 7u);
  const PairedDifference d = paired_mae_difference(a, b);
  EXPECT_EQ(d.pairs, 2);
  EXPECT_NEAR(d.difference, 0.1, 1e-6);  // (0.2 + 0.4) / 2 - (0.1 + 0.3) / 2
  // Every pair differs by 0.1: so does every resample.
  EXPECT_NEAR(d.interval.low, 0.1, 1e-6);
  EXPECT_NEAR(d.interval.high, 0.1, 1e-6);
  EvalReport unpaired = b;
  for (EpisodeScore& e : unpaired.episodes) e.seed += 100;
  EXPECT_EQ(paired_mae_difference(a, unpaired).pairs, 0);
  EXPECT_TRUE(std::isnan(paired_mae_difference(a, unpaired).difference)) << "no pair: not measured";
}

// A branch of another episode (an imported demo's: the "branch_of" attribute) is drawn for its
// parent's index, so the two never straddle the split; anything else for its own.
TEST(Evaluator, ABranchFallsOnItsParentsSideOfTheSplit) {
  EXPECT_EQ(split_index(12, "demo_3"), 3);
  EXPECT_EQ(split_index(12, ""), 12);
  EXPECT_EQ(split_index(12, "demo_"), 12);
  EXPECT_EQ(split_index(12, "demo_3x"), 12);
  EXPECT_EQ(split_index(12, "lift.hdf5/demo_3"), 12);
  for (int parent = 0; parent < 50; ++parent)
    EXPECT_EQ(in_test_split(5, 0.3, split_index(1000 + parent, "demo_" + std::to_string(parent))),
              in_test_split(5, 0.3, parent));
}

TEST(Evaluator, SplitIsFixedBySeedAndWrittenIntoTheDataset) {
  const std::string dir = tiny_dataset();
  DatasetReader data(dir);
  EvalOptions o;
  o.split = "test";
  o.test_fraction = 0.5;
  const auto a = split_indices(data, o.split_options());
  EXPECT_TRUE(fs::exists(dir + "/split.json"));
  const auto b = split_indices(data, o.split_options());
  EXPECT_EQ(a, b);
  o.split = "train";
  const auto train = split_indices(data, o.split_options());
  EXPECT_EQ(a.size() + train.size(), 2u);
  // Once drawn, the file's seed and fraction hold, whatever a later call asks for, and the rule
  // places each episode by its index alone (as the shards' robomimic masks do).
  o.split = "test";
  o.split_seed = 77;
  o.test_fraction = 0.9;
  EXPECT_EQ(split_indices(data, o.split_options()), a);
  for (int i : {0, 1})
    EXPECT_EQ(std::count(a.begin(), a.end(), i) == 1, in_test_split(0, 0.5, i));
  o.split = "train";
  // A damaged split file is named, never read as an empty test side.
  { std::ofstream(dir + "/split.json") << "{\"seed\": 0, \"test\": [1, "; }
  try {
    split_indices(data, o.split_options());
    ADD_FAILURE() << "a damaged split.json was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("split.json: not a split file"), std::string::npos) << e.what();
  }
  o.split = "both";
  EXPECT_THROW(split_indices(data, o.split_options()), ConfigError);
}

TEST(SwiftExport, HasTheMsSwiftKeysAndOneImageTagPerImage) {
  DatasetReader data(tiny_dataset());
  for (int history : {0, 2, 3}) {
    SwiftOptions o;
    o.history = history;
    o.prompt_file = std::string(DR_SOURCE_DIR) + "/configs/prompts/reward_prompt.txt";
    const std::string out = ::testing::TempDir() + "swift_test_" + std::to_string(history) + ".jsonl";
    const SwiftExport written = export_swift(data, o, out);
    EXPECT_EQ(written.samples, 7);
    // The contract beside it says what the samples show: the prompt, the history, the encoding.
    const VlmContract c = VlmContract::load(written.contract_path);
    EXPECT_EQ(written.contract_path, ::testing::TempDir() + "swift_test_" + std::to_string(history) + ".contract.json");
    EXPECT_EQ(c.history, history);
    EXPECT_DOUBLE_EQ(c.history_stride, 0.2);
    EXPECT_EQ(c.image_encoding, "jpeg");
    EXPECT_EQ(c.camera, "exterior");
    std::ifstream in(out);
    std::string line;
    int lines = 0;
    while (std::getline(in, line)) {
      // ms-swift's messages + images layout: system prompt, user turn with one <image> tag per
      // image, the reward with 3 decimals as the answer.
      const nlohmann::json j = nlohmann::json::parse(line);
      ASSERT_EQ(j.size(), 2u) << line.substr(0, 300);
      const auto& msg = j.at("messages");
      ASSERT_EQ(msg.size(), 3u);
      EXPECT_EQ(msg[0].at("role"), "system");
      EXPECT_EQ(msg[0].at("content").get<std::string>().rfind("You are a robot manipulation evaluator.", 0), 0u);
      EXPECT_EQ(msg[1].at("role"), "user");
      const std::string user = msg[1].at("content");
      std::string tags;
      for (int k = 0; k <= history; ++k) tags += "<image>";
      EXPECT_EQ(user.rfind(tags + "Task: put the lemon in the bowl.", 0), 0u) << user;
      EXPECT_EQ(msg[2].at("role"), "assistant");
      EXPECT_TRUE(std::regex_match(msg[2].at("content").get<std::string>(), std::regex(R"([01]\.\d{3})")));
      EXPECT_EQ(msg[0].at("content").get<std::string>(), c.system_prompt);
      EXPECT_EQ(user.substr(tags.size()), VlmContract::user_text("put the lemon in the bowl"));
      const auto& images = j.at("images");
      ASSERT_EQ(images.size(), static_cast<size_t>(history + 1));
      for (const auto& image : images) EXPECT_TRUE(fs::exists(image.get<std::string>())) << image;
      ++lines;
    }
    EXPECT_EQ(lines, 7);
  }
  SwiftOptions bad;
  bad.history = 4;
  EXPECT_THROW(export_swift(data, bad, ::testing::TempDir() + "x.jsonl"), ConfigError);
}

TEST(SwiftExport, TheTrainAndTestSidesShareNoEpisode) {
  const std::string dir = tiny_dataset();
  DatasetReader data(dir);
  SwiftOptions o;
  o.prompt_file = std::string(DR_SOURCE_DIR) + "/configs/prompts/reward_prompt.txt";
  o.split.test_fraction = 0.7;  // with split seed 0: demo_0 on the test side, demo_1 on the train side
  std::map<std::string, std::set<std::string>> episodes;  // side -> episode image folders
  long samples = 0;
  for (const std::string side : {"train", "test"}) {
    o.split.side = side;
    const std::string out = ::testing::TempDir() + "swift_split_" + side + ".jsonl";
    samples += export_swift(data, o, out).samples;
    std::ifstream in(out);
    for (std::string line; std::getline(in, line);) {
      const nlohmann::json sample = nlohmann::json::parse(line);
      for (const auto& image : sample.at("images"))
        episodes[side].insert(fs::path(image.get<std::string>()).parent_path().filename().string());
    }
  }
  EXPECT_EQ(samples, 7);  // every frame on one side
  for (const std::string& e : episodes["train"]) EXPECT_EQ(episodes["test"].count(e), 0u) << e << " is on both sides";
  // The sides are those of split.json, which `train` and `eval --split test` read.
  EXPECT_EQ(episodes["test"], std::set<std::string>{"demo_0"});
  EXPECT_EQ(episodes["train"], std::set<std::string>{"demo_1"});
  SplitOptions test{"test", 0, 0.7};
  std::set<std::string> eval_side;
  for (int i : split_indices(data, test)) eval_side.insert("demo_" + std::to_string(i));
  EXPECT_EQ(episodes["test"], eval_side);
}

TEST(SwiftExport, ASideWithoutEpisodesIsAnErrorNotAnEmptyFile) {
  DatasetReader data(tiny_dataset());
  SwiftOptions o;
  o.prompt_file = std::string(DR_SOURCE_DIR) + "/configs/prompts/reward_prompt.txt";
  o.split = SplitOptions{"test", 0, 0.0};  // nothing on the test side
  const std::string out = ::testing::TempDir() + "swift_empty_side.jsonl";
  fs::remove(out);
  try {
    export_swift(data, o, out);
    ADD_FAILURE() << "an empty side was exported";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("the test side of '"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("' holds no episode"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
}

// Episodes whose frames show one path of the hand towards the object (the same measured progress),
// labelled `scale` times the progress along it.
EpisodeResult along_path(const std::string& mode, double scale) {
  std::vector<double> labels;
  for (int t = 0; t < 10; ++t) labels.push_back(scale * t / 9.0);
  EpisodeResult r = synthetic(mode, labels);
  for (int t = 0; t < 10; ++t) {
    r.record.frames[static_cast<size_t>(t)].ee_pose.translation() = Vec3(0.3 + 0.02 * t, 0.0, 0.4 - 0.03 * t);
    r.record.frames[static_cast<size_t>(t)].object_pose.translation() = Vec3(0.5, 0.0, 0.03);
    r.record.frames[static_cast<size_t>(t)].progress = t / 9.0;
  }
  return r;
}

// What frames show fixes the label: no floor. The same frames with two labels: a floor of half
// their difference (the median of the neighbours is one of the two).
TEST(KnnReference, IsZeroWhenTheFramesFixTheLabelAndTheLabelGapWhenTheyCannot) {
  const std::string dir = ::testing::TempDir() + "knn_reference";
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    Hdf5ShardWriter w(dir + "/data_000.hdf5", "{}");
    w.write(0, along_path("success", 1.0), "d");
    w.write(1, along_path("success", 1.0), "d");
    w.write(2, along_path("smooth", 0.5), "d");
    w.write(3, along_path("smooth", 0.5), "d");
  }
  DatasetReader data(dir);
  KnnReferenceOptions o;
  o.neighbours = 1;
  EXPECT_NEAR(knn_reference(data, {0, 1}, o).mae.at("all"), 0.0, 1e-6);
  o.neighbours = 3;
  const KnnReference both = knn_reference(data, {0, 1, 2, 3}, o);
  double gap = 0;  // |t/9 - 0.5 t/9| over the ten frames
  for (int t = 0; t < 10; ++t) gap += 0.5 * t / 9.0 / 10.0;
  EXPECT_NEAR(both.mae.at("all"), gap, 2e-3);
  EXPECT_NEAR(both.mae.at("smooth"), gap, 2e-3);
  EXPECT_EQ(both.frames.at("all"), 40);
  EXPECT_TRUE(knn_reference(data, {0}, o).mae.empty()) << "one episode: no neighbours, n/a";
}

}  // namespace
}  // namespace densereward
