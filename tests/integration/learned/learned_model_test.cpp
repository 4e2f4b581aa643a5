// The learned reward model end to end on a dataset the product generated (CTest fixture
// learned_dataset) and the model `densereward train` made from its train split (learned_model):
// training lowers the loss, the model beats time_linear on the test split, loading and ONNX export
// score the same, training is deterministic and resumes exactly, and bad input gets clear errors.
#include <gtest/gtest.h>
#include <onnx/onnx_pb.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/config/pipeline_config.h"
#include "core/dataset/candidate_groups.h"
#include "core/dataset/hdf5_reader.h"
#include "core/evaluation/evaluator.h"
#include "core/plugin_loader/plugin_registry.h"
#include "core/training/training_data.h"
#include "densereward/reward_trainer.h"

namespace densereward {
namespace {

namespace fs = std::filesystem;

const std::string kDir = DR_LEARNED_DIR;
const std::string kDataset = kDir + "/dataset";
const std::string kModel = kDir + "/model.pt";

std::string scratch(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "learned_" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

class LearnedModel : public ::testing::Test {
 protected:
  LearnedModel() : registry({DR_PLUGIN_DIR}) {}

  // A plugin from a YAML block, checked like a config file's.
  template <class Interface>
  PluginPtr<Interface> make(const std::string& slot, const std::string& block) {
    const PipelineConfig cfg =
        PipelineConfig::parse("schema_version: 1\n" + slot + ": " + block + "\n", "test", kDir, {}, registry);
    const ConfigBlock& b = cfg.require(slot);
    return registry.create<Interface>(*b.factory, b.params);
  }
  PluginPtr<Scorer> scorer(const std::string& block) { return make<Scorer>("scorer", block); }
  PluginPtr<RewardTrainer> trainer(const std::string& block) { return make<RewardTrainer>("trainer", block); }

  // The error text of creating a scorer, empty when it is created.
  std::string scorer_error(const std::string& block) {
    try {
      scorer(block);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  }

  EvalReport eval_test_split(Scorer& s, const std::string& name) {
    DatasetReader data(kDataset);
    EvalOptions o;
    o.split = "test";
    return evaluate(data, s, name, o);
  }

  PluginRegistry registry;
};

std::vector<double> all_predictions(const EvalReport& r) {
  std::vector<double> v;
  for (const auto& e : r.episodes) v.insert(v.end(), e.predicted.begin(), e.predicted.end());
  return v;
}

TEST_F(LearnedModel, TrainingLowersTheLossAndKeepsTwoCheckpoints) {
  std::ifstream in(kModel + ".json");
  ASSERT_TRUE(in) << "the learned_train_cli fixture writes " << kModel << ".json";
  const nlohmann::json j = nlohmann::json::parse(in);
  const auto loss = j.at("epoch_loss").get<std::vector<double>>();
  ASSERT_EQ(loss.size(), 6u);
  EXPECT_LT(loss.back(), 0.6 * loss.front()) << j.dump();
  const auto val = j.at("epoch_val_mae").get<std::vector<double>>();
  ASSERT_EQ(val.size(), 6u);
  EXPECT_GT(j.at("validation_frames").get<long>(), 0);
  // The model file holds the epoch with the lowest validation MAE.
  const int best = j.at("best_epoch");
  ASSERT_GE(best, 1);
  EXPECT_EQ(val[static_cast<size_t>(best - 1)], *std::min_element(val.begin(), val.end())) << j.dump();
  EXPECT_TRUE(fs::exists(kDir + "/model_checkpoints/best.pt"));
  EXPECT_TRUE(fs::exists(kDir + "/model_checkpoints/epoch_0006.pt"));
  EXPECT_TRUE(fs::exists(kDir + "/model_checkpoints/epoch_0005.pt"));
  EXPECT_FALSE(fs::exists(kDir + "/model_checkpoints/epoch_0004.pt"));
}

TEST_F(LearnedModel, BeatsTimeLinearOnTheTestSplit) {
  auto learned = scorer("{ plugin: learned, model: model.pt }");
  EXPECT_EQ(learned->history_length(), 2);
  EXPECT_EQ(learned->history_stride(), 0.2);
  EXPECT_EQ(learned->cameras(), (std::vector<std::string>{"exterior", "wrist"})) << "v2 sees both cameras";
  auto linear = scorer("{ plugin: time_linear }");
  const EvalReport l = eval_test_split(*learned, "learned");
  const EvalReport t = eval_test_split(*linear, "time_linear");
  ASSERT_GT(l.episodes.size(), 0u);
  int failures = 0;
  for (const auto& e : l.episodes) failures += e.mode != "success";
  EXPECT_GT(failures, 0) << "the test split holds failure episodes";
  EXPECT_EQ(l.errors, 0);
  EXPECT_LT(l.mae.at("all").at("all"), t.mae.at("all").at("all")) << eval_markdown(l) << eval_markdown(t);
  for (double v : all_predictions(l)) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 1.0);
  }
}

TEST_F(LearnedModel, LoadingTheFileTwiceGivesIdenticalScores) {
  auto a = scorer("{ plugin: learned, model: model.pt }");
  auto b = scorer("{ plugin: learned, model: model.pt }");
  const auto pa = all_predictions(eval_test_split(*a, "a"));
  EXPECT_EQ(pa, all_predictions(eval_test_split(*b, "b")));
  // Other batch boundaries change the kernels' summation order, not the scores beyond float noise.
  auto c = scorer("{ plugin: learned, model: model.pt, batch: 7 }");
  const auto pc = all_predictions(eval_test_split(*c, "c"));
  ASSERT_EQ(pa.size(), pc.size());
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_NEAR(pa[i], pc[i], 1e-5) << i;
}

TEST_F(LearnedModel, OnnxExportScoresLikeLibtorch) {
  const std::string dir = scratch("onnx");
  auto t = trainer("{ plugin: learned_trainer }");
  const Status s = t->export_model(kModel, "onnx", dir + "/model.onnx");
  ASSERT_TRUE(s) << s.message();
  // A standard graph: free batch dimension, the input contract in its metadata.
  onnx::ModelProto m;
  std::ifstream in(dir + "/model.onnx", std::ios::binary);
  ASSERT_TRUE(m.ParseFromIstream(&in));
  ASSERT_EQ(m.graph().input_size(), 2);
  EXPECT_EQ(m.graph().input(0).name(), "frames");
  EXPECT_EQ(m.graph().input(0).type().tensor_type().shape().dim(0).dim_param(), "batch");
  EXPECT_EQ(m.graph().input(0).type().tensor_type().shape().dim(1).dim_value(), 18) << "3 (H + 1) channels for each of two cameras";
  std::map<std::string, std::string> meta;
  for (const auto& p : m.metadata_props()) meta[p.key()] = p.value();
  EXPECT_EQ(meta["densereward.history"], "2");
  EXPECT_EQ(meta["densereward.history_stride_s"], "0.2");
  EXPECT_EQ(meta["densereward.cameras"], "exterior,wrist");
  EXPECT_EQ(meta["densereward.arch"], "v2");

  auto torch_scorer = scorer("{ plugin: learned, model: model.pt }");
  auto onnx_scorer = scorer("{ plugin: onnx, model: " + dir + "/model.onnx }");
  EXPECT_EQ(onnx_scorer->history_length(), 2);
  EXPECT_EQ(onnx_scorer->history_stride(), 0.2);
  EXPECT_EQ(onnx_scorer->cameras(), torch_scorer->cameras());
  const auto a = all_predictions(eval_test_split(*torch_scorer, "learned"));
  const auto b = all_predictions(eval_test_split(*onnx_scorer, "onnx"));
  ASSERT_EQ(a.size(), b.size());
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
  EXPECT_LT(worst, 1e-4) << "over " << a.size() << " frames";
}

// Trains on the train split with `epochs` epochs of 192 samples into `model`.
// With `kill_after` > 0 the run is stopped once that epoch is done, as if killed there.
TrainingResult quick_train(PluginPtr<RewardTrainer> t, const std::string& model, const std::string& checkpoints,
                           bool resume, const std::atomic<bool>* stop = nullptr, int kill_after = 0) {
  DatasetReader data(kDataset);
  TrainingSelection sel;
  feed_trainer(data, *t, sel);
  TrainingJob job;
  job.model_path = model;
  job.checkpoint_dir = checkpoints;
  job.resume = resume;
  job.stop = stop;
  std::atomic<bool> killed{false};
  if (kill_after > 0) {
    job.stop = &killed;
    job.progress = [&](const TrainingProgress& p) {
      if (p.epoch_done && p.epoch == kill_after) killed = true;
    };
  }
  Result<TrainingResult> r = t->train(job);
  if (!r) ADD_FAILURE() << r.message();
  return r ? *r : TrainingResult{};
}

TEST_F(LearnedModel, TrainingIsDeterministicAndResumesExactly) {
  const std::string dir = scratch("resume");
  const std::string opts = "plugin: learned_trainer, epoch_samples: 192, batch: 32, seed: 3, size: 64";
  // Two epochs straight through, twice.
  const TrainingResult a = quick_train(trainer("{ " + opts + ", epochs: 2 }"), dir + "/a.pt", dir + "/a", false);
  const TrainingResult b = quick_train(trainer("{ " + opts + ", epochs: 2 }"), dir + "/b.pt", dir + "/b", false);
  EXPECT_EQ(a.epoch_loss, b.epoch_loss);
  // Killed after one epoch, then a new process's worth of trainer resuming (the learning-rate
  // schedule spans the two epochs in both).
  EXPECT_TRUE(quick_train(trainer("{ " + opts + ", epochs: 2 }"), dir + "/c1.pt", dir + "/c", false, nullptr, 1).stopped);
  const TrainingResult c = quick_train(trainer("{ " + opts + ", epochs: 2 }"), dir + "/c.pt", dir + "/c", true);
  EXPECT_EQ(c.resumed_at_epoch, 1);
  EXPECT_EQ(c.epoch_loss, a.epoch_loss);
  EXPECT_EQ(c.epoch_val_mae, a.epoch_val_mae);
  auto sa = scorer("{ plugin: learned, model: " + dir + "/a.pt }");
  auto sc = scorer("{ plugin: learned, model: " + dir + "/c.pt }");
  EXPECT_EQ(all_predictions(eval_test_split(*sa, "a")), all_predictions(eval_test_split(*sc, "c")));

  // Resuming another run's checkpoints is refused; so is starting over on top of them.
  DatasetReader data(kDataset);
  auto other = trainer("{ " + opts + ", epochs: 2, learning_rate: 0.01 }");
  feed_trainer(data, *other, TrainingSelection{});
  TrainingJob job;
  job.model_path = dir + "/x.pt";
  job.checkpoint_dir = dir + "/c";
  job.resume = true;
  Result<TrainingResult> r = other->train(job);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("made by another run"), std::string::npos) << r.message();
  job.resume = false;
  r = other->train(job);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("holds checkpoints of another run"), std::string::npos) << r.message();

  // A stop request: no model file, resumable.
  std::atomic<bool> stop{true};
  const TrainingResult s = quick_train(trainer("{ " + opts + ", epochs: 2 }"), dir + "/s.pt", dir + "/s", false, &stop);
  EXPECT_TRUE(s.stopped);
  EXPECT_FALSE(fs::exists(dir + "/s.pt"));
}

// `init`: training starts from a model's weights. With a learning rate too small to move them, one
// step from the fixture's model keeps its scores, while the same step from seeded random weights
// does not; a start model of other inputs, or none at that path, is refused naming `init`.
TEST_F(LearnedModel, FineTuningStartsFromTheInitModel) {
  const std::string dir = scratch("init");
  const std::string common = "plugin: learned_trainer, epochs: 1, epoch_samples: 64, batch: 64, "
                             "learning_rate: 0.000001, seed: 5";
  const std::string opts = common + ", size: 64";
  quick_train(trainer("{ " + opts + ", init: " + kModel + " }"), dir + "/tuned.pt", dir + "/tuned", false);
  quick_train(trainer("{ " + opts + " }"), dir + "/fresh.pt", dir + "/fresh", false);
  auto base = scorer("{ plugin: learned, model: " + kModel + " }");
  auto tuned = scorer("{ plugin: learned, model: " + dir + "/tuned.pt }");
  auto fresh = scorer("{ plugin: learned, model: " + dir + "/fresh.pt }");
  const std::vector<double> b = all_predictions(eval_test_split(*base, "base"));
  const std::vector<double> t = all_predictions(eval_test_split(*tuned, "tuned"));
  const std::vector<double> f = all_predictions(eval_test_split(*fresh, "fresh"));
  ASSERT_EQ(b.size(), t.size());
  ASSERT_EQ(b.size(), f.size());
  ASSERT_FALSE(b.empty());
  double to_tuned = 0, to_fresh = 0;
  for (size_t i = 0; i < b.size(); ++i) {
    to_tuned += std::abs(t[i] - b[i]) / static_cast<double>(b.size());
    to_fresh += std::abs(f[i] - b[i]) / static_cast<double>(b.size());
  }
  EXPECT_LT(to_tuned, 0.02) << "fine-tuned scores moved from the start model's";
  EXPECT_GT(to_fresh, 0.05) << "a fresh model scores like the trained one: the comparison shows nothing";

  // A start model of another input size: refused when training starts, naming both.
  DatasetReader data(kDataset);
  auto other = trainer("{ " + common + ", size: 96, init: " + kModel + " }");
  feed_trainer(data, *other, TrainingSelection{});
  TrainingJob job;
  job.model_path = dir + "/x.pt";
  job.checkpoint_dir = dir + "/x";
  const Result<TrainingResult> r = other->train(job);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("init: '" + kModel + "' is a model of v2"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("size 64, text_dim 64; this training is v2"), std::string::npos) << r.message();
  EXPECT_FALSE(fs::exists(dir + "/x.pt"));
  // No file at that path: refused when the trainer is made.
  try {
    trainer("{ " + opts + ", init: " + dir + "/missing.pt }");
    ADD_FAILURE() << "a missing init model was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("init: the model file '" + dir + "/missing.pt' does not exist"),
              std::string::npos)
        << e.what();
  }
}

// scorer.ensemble: the score is the mean of the models' rewards; a member of other inputs or no
// file is refused, naming it.
TEST_F(LearnedModel, AnEnsembleScoresTheMeanOfItsModels) {
  const std::string dir = scratch("ensemble");
  const std::string common = "plugin: learned_trainer, epochs: 1, epoch_samples: 64, batch: 64, seed: 11";
  quick_train(trainer("{ " + common + ", size: 64 }"), dir + "/other.pt", dir + "/other", false);
  auto a = scorer("{ plugin: learned, model: " + kModel + " }");
  auto b = scorer("{ plugin: learned, model: " + dir + "/other.pt }");
  auto ab = scorer("{ plugin: learned, model: " + kModel + ", ensemble: [" + dir + "/other.pt] }");
  EXPECT_EQ(ab->history_length(), a->history_length());
  EXPECT_EQ(ab->cameras(), a->cameras());
  const std::vector<double> pa = all_predictions(eval_test_split(*a, "a"));
  const std::vector<double> pb = all_predictions(eval_test_split(*b, "b"));
  const std::vector<double> pab = all_predictions(eval_test_split(*ab, "ab"));
  ASSERT_FALSE(pa.empty());
  ASSERT_EQ(pa.size(), pb.size());
  ASSERT_EQ(pa.size(), pab.size());
  double apart = 0;
  for (size_t i = 0; i < pa.size(); ++i) {
    apart += std::abs(pa[i] - pb[i]) / static_cast<double>(pa.size());
    EXPECT_NEAR(pab[i], 0.5 * (pa[i] + pb[i]), 1e-5) << i;
  }
  EXPECT_GT(apart, 0.02) << "the two models score alike: the mean shows nothing";
  // The ONNX scorer's ensemble of the same two models, exported, scores alike.
  auto t = trainer("{ plugin: learned_trainer }");
  ASSERT_TRUE(t->export_model(kModel, "onnx", dir + "/a.onnx"));
  ASSERT_TRUE(t->export_model(dir + "/other.pt", "onnx", dir + "/other.onnx"));
  auto onnx_ab = scorer("{ plugin: onnx, model: " + dir + "/a.onnx, ensemble: [" + dir + "/other.onnx] }");
  const std::vector<double> po = all_predictions(eval_test_split(*onnx_ab, "onnx_ab"));
  ASSERT_EQ(po.size(), pab.size());
  for (size_t i = 0; i < po.size(); ++i) EXPECT_NEAR(po[i], pab[i], 1e-4) << i;

  quick_train(trainer("{ " + common + ", size: 96 }"), dir + "/large.pt", dir + "/large", false);
  std::string e = scorer_error("{ plugin: learned, model: " + kModel + ", ensemble: [" + dir + "/large.pt] }");
  EXPECT_NE(e.find("scorer.ensemble: " + dir + "/large.pt is a model of v2"), std::string::npos) << e;
  EXPECT_NE(e.find("size 96"), std::string::npos) << e;
  EXPECT_NE(e.find(kModel + " (scorer.model) is v2"), std::string::npos) << e;
  e = scorer_error("{ plugin: learned, model: " + kModel + ", ensemble: [" + dir + "/missing.pt] }");
  EXPECT_NE(e.find(dir + "/missing.pt: model file does not exist"), std::string::npos) << e;
  ASSERT_TRUE(t->export_model(dir + "/large.pt", "onnx", dir + "/large.onnx"));
  e = scorer_error("{ plugin: onnx, model: " + dir + "/a.onnx, ensemble: [" + dir + "/large.onnx] }");
  EXPECT_NE(e.find("scorer.ensemble: " + dir + "/large.onnx takes"), std::string::npos) << e;
  EXPECT_NE(e.find("size 96"), std::string::npos) << e;
  EXPECT_NE(e.find(dir + "/a.onnx (scorer.model) takes"), std::string::npos) << e;
}

TEST_F(LearnedModel, BadModelFilesGetClearErrors) {
  const std::string dir = scratch("bad");
  std::string e = scorer_error("{ plugin: learned, model: " + dir + "/missing.pt }");
  EXPECT_NE(e.find(dir + "/missing.pt: model file does not exist"), std::string::npos) << e;
  e = scorer_error("{ plugin: learned }");
  EXPECT_NE(e.find("scorer.model"), std::string::npos) << e;
  // Truncated: the first half of a real model file.
  {
    std::ifstream in(kModel, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir + "/half.pt", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  e = scorer_error("{ plugin: learned, model: " + dir + "/half.pt }");
  EXPECT_NE(e.find(dir + "/half.pt: cannot read the model file"), std::string::npos) << e;
  // Not a model at all.
  e = scorer_error("{ plugin: learned, model: " + kDataset + "/stats.json }");
  EXPECT_NE(e.find("stats.json: cannot read the model file"), std::string::npos) << e;

  // ONNX: truncated, and graphs of the wrong shape, built here.
  std::ofstream(dir + "/half.onnx", std::ios::binary) << "\x08\x07\x12\x0b" << "densere";
  e = scorer_error("{ plugin: onnx, model: " + dir + "/half.onnx }");
  EXPECT_NE(e.find("not an ONNX model"), std::string::npos) << e;
  auto graph = [&](const std::string& file, std::vector<std::vector<std::int64_t>> inputs) {
    onnx::ModelProto m;
    m.set_ir_version(7);
    m.add_opset_import()->set_version(11);
    auto* g = m.mutable_graph();
    g->set_name("g");
    for (size_t i = 0; i < inputs.size(); ++i) {
      auto* vi = g->add_input();
      vi->set_name("in" + std::to_string(i));
      auto* tt = vi->mutable_type()->mutable_tensor_type();
      tt->set_elem_type(onnx::TensorProto::FLOAT);
      for (auto d : inputs[i]) tt->mutable_shape()->add_dim()->set_dim_value(d);
    }
    auto* n = g->add_node();
    n->set_op_type("Identity");
    n->add_input("in0");
    n->add_output("out");
    g->add_output()->set_name("out");
    std::ofstream out(dir + "/" + file, std::ios::binary);
    m.SerializeToOstream(&out);
  };
  graph("channels.onnx", {{1, 10, 64, 64}, {1, 64}});
  e = scorer_error("{ plugin: onnx, model: " + dir + "/channels.onnx }");
  EXPECT_NE(e.find("has shape [N, 10, 64, 64]"), std::string::npos) << e;
  graph("no_text.onnx", {{1, 9, 64, 64}});
  e = scorer_error("{ plugin: onnx, model: " + dir + "/no_text.onnx }");
  EXPECT_NE(e.find("needs a 4-D frames input and a 2-D instruction input"), std::string::npos) << e;
}

TEST_F(LearnedModel, HistoryLengthTheModelWasNotTrainedWithIsRefused) {
  std::string e = scorer_error("{ plugin: learned, model: model.pt, history: 3 }");
  EXPECT_NE(e.find("trained with 2 history frames"), std::string::npos) << e;
  EXPECT_EQ(scorer_error("{ plugin: learned, model: model.pt, history: 2 }"), "");
  // Another stride or camera set than the model's.
  e = scorer_error("{ plugin: learned, model: model.pt, history_stride: 0.5 }");
  EXPECT_NE(e.find("scorer.history_stride is 0.5"), std::string::npos) << e;
  EXPECT_NE(e.find("trained with 0.2 s between history frames"), std::string::npos) << e;
  e = scorer_error("{ plugin: learned, model: model.pt, cameras: [exterior] }");
  EXPECT_NE(e.find("scorer.cameras is [exterior] but"), std::string::npos) << e;
  EXPECT_NE(e.find("was trained on [exterior, wrist]"), std::string::npos) << e;
  EXPECT_EQ(scorer_error("{ plugin: learned, model: model.pt, history_stride: 0.2, cameras: [exterior, wrist] }"), "");
  // An input with another number of history frames (a service caller) is refused per input.
  auto s = scorer("{ plugin: learned, model: model.pt }");
  Image frame;
  frame.width = frame.height = 32;
  frame.pixels.assign(32 * 32 * 3, 90);
  ScoreInput good, bad, one_camera;
  good.instruction = bad.instruction = "put the can in the bowl";
  good.current = bad.current = frame.view();
  good.history = {frame.view(), frame.view()};
  one_camera = good;
  good.more = {CameraFrames{{frame.view(), frame.view()}, frame.view()}};
  bad.history = {frame.view()};
  bad.more = {CameraFrames{{frame.view()}, frame.view()}};
  const auto r = s->score_batch(std::vector<ScoreInput>{good, bad, good, one_camera});
  ASSERT_EQ(r.size(), 4u);
  EXPECT_TRUE(r[0]);
  ASSERT_FALSE(r[1]);
  EXPECT_NE(r[1].message().find("takes 2 history frames, the input has 1"), std::string::npos) << r[1].message();
  ASSERT_TRUE(r[2]);
  EXPECT_EQ(*r[0], *r[2]);
  ASSERT_FALSE(r[3]);
  EXPECT_NE(r[3].message().find("the model sees 2 cameras (exterior, wrist), the input has 1"), std::string::npos)
      << r[3].message();
}

TEST_F(LearnedModel, ModesTheDatasetLacksAreRefused) {
  DatasetReader data(kDataset);
  auto t = trainer("{ plugin: learned_trainer }");
  TrainingSelection sel;
  sel.modes = {"success", "slip"};
  try {
    feed_trainer(data, *t, sel);
    FAIL() << "a mode the dataset lacks was accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no episodes of mode 'slip'"), std::string::npos) << m;
    EXPECT_NE(m.find("collision, fall, miss, recover, smooth, success"), std::string::npos) << m;
  }
}

struct CliRun {
  int code = -1;
  std::string output;  // stdout and stderr together
};

// A shell command line's exit status and output.
CliRun shell(const std::string& command) {
  CliRun r;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) r.output.append(buf, n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

CliRun cli(const std::string& args) { return shell(std::string(DR_CLI) + " " + args); }

TEST_F(LearnedModel, CommandLineErrorsNameTheProblemAndKeepWhatWasWritten) {
  const std::string dir = scratch("cli");
  const std::string model = dir + "/model.pt";
  std::ofstream(model) << "an earlier model";
  CliRun r = cli("train " + kDataset + " --out " + model + " --modes success,slip");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("no episodes of mode 'slip'"), std::string::npos) << r.output;
  r = cli("train " + kDataset + " --out " + model + " --resume --checkpoints " + dir + "/none");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("nothing to resume"), std::string::npos) << r.output;
  r = cli("train " + dir + "/no_dataset --out " + model);
  EXPECT_EQ(r.code, 2) << r.output;
  std::ifstream in(model);
  const std::string kept((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(kept, "an earlier model");
  r = cli("eval " + kDataset + " --scorer learned --set scorer.model=" + dir + "/missing.pt");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find(dir + "/missing.pt: model file does not exist"), std::string::npos) << r.output;
  r = cli("export onnx " + dir + "/missing.pt --out " + dir + "/m.onnx");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("missing.pt: model file does not exist"), std::string::npos) << r.output;
  // A key no scorer of the command declares.
  r = cli("eval " + kDataset + " --scorer time_linear --scorer constant --set scorer.model=x.pt");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("no scorer of this command (time_linear, constant) has the key 'model'"), std::string::npos)
      << r.output;
  // A scorer that scores no frame measured nothing: n/a in the files, and the command fails.
  r = cli("eval " + kDataset + " --scorer flaky --set scorer.every_frame=true --plugin-path " + DR_FIXTURE_SCORER_DIR +
          " --plots-per-mode 0 --out " + dir + "/unscored");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("error: scorer 'flaky' scored none of the"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(first reason: fixture: every frame)"), std::string::npos) << r.output;
  std::ifstream md(dir + "/unscored/eval.md");
  const std::string table((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(table.find("| n/a |"), std::string::npos) << table;
}

// The model was trained on the train side of kDataset's split: testing it on every episode (its own
// training scenes among them) is refused naming both sets and a shared seed; the test side passes.
TEST_F(LearnedModel, ATestSetSharingATrainingSceneIsRefused) {
  std::ifstream in(kModel + ".json");
  const auto seeds = nlohmann::json::parse(in).at("scene_seeds").get<std::vector<std::uint64_t>>();
  ASSERT_FALSE(seeds.empty());
  const std::string dir = scratch("overlap");
  CliRun r = cli("eval " + kDataset + " --scorer learned --split all --set scorer.model=" + kModel + " --out " + dir);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(kDataset + " (test set) shares"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(training set of " + kModel + ")"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("seed " + std::to_string(seeds.front())), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/eval.md"));
  r = cli("eval " + kDataset + " --scorer learned --split test --set scorer.model=" + kModel + " --out " + dir);
  EXPECT_EQ(r.code, 0) << r.output;
  // The same model as a member of an ensemble, beside a copy with no training record.
  fs::copy_file(kModel, dir + "/copy.pt");
  r = cli("eval " + kDataset + " --scorer learned --split all --set scorer.model=" + dir + "/copy.pt" +
          " --set 'scorer.ensemble=[" + kModel + "]' --out " + dir + "/ensemble");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("(training set of " + kModel + ")"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/ensemble/eval.md"));
}

}  // namespace
}  // namespace densereward

namespace densereward {
namespace {

// Candidate groups end to end: `mpc --record-groups` writes a file the trainer takes with
// `train --groups` (the groups' scenes kept in the training record), a model is not steered
// through the scenes it was trained on, and groups of other frames than the trainer's are refused.
TEST_F(LearnedModel, CandidateGroupsFromMpcTrainTheRankingLoss) {
  const std::string dir = scratch("groups");
  const std::string groups = dir + "/groups.h5";
  const std::string mpc_args = std::string(DR_SOURCE_DIR) + "/configs/mpc.yaml --no-videos --set mpc.episodes=2 " +
                               "--set mpc.steps=2 --set 'mpc.tasks=[can]' --set mpc.workers=1 --set mpc.record_size=64 ";
  CliRun r = cli("mpc " + mpc_args + "--scorer oracle_label --record-groups " + groups + " --out " + dir + "/mpc");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("wrote 4 candidate groups to " + groups), std::string::npos) << r.output;
  const CandidateGroupReader reader(groups);
  EXPECT_EQ(reader.shape().describe(), "cameras exterior+wrist, history 2, stride 0.2 s, 64 px");
  ASSERT_EQ(reader.groups().size(), 4u);
  for (const CandidateGroup& g : reader.groups()) {
    ASSERT_EQ(g.labels.size(), 28u);
    EXPECT_EQ(g.chooser, "oracle_label");
    EXPECT_EQ(g.scores, g.labels);  // oracle_label scores a candidate by its label
    for (float l : g.labels) {
      EXPECT_GE(l, 0.0f);
      EXPECT_LE(l, 1.0f);
    }
  }
  EXPECT_EQ(reader.frames(3).size(), 28u);
  EXPECT_EQ(reader.frames(3)[27].size(), 6u);

  const std::string model = dir + "/model.pt";
  auto train_args = [&](const std::string& out) {
    return "train " + kDataset + " --groups " + groups + " --out " + out +
           " --epochs 1 --set trainer.size=64 --set trainer.epoch_samples=64 --set trainer.threads=2 --validation 0.5";
  };
  r = cli(train_args(model));
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(model + ".json");
  const nlohmann::json record = nlohmann::json::parse(in);
  EXPECT_EQ(record.at("train_groups").get<int>() + record.at("validation_groups").get<int>(), 4);
  const auto seeds = record.at("scene_seeds").get<std::vector<std::uint64_t>>();
  EXPECT_NE(std::find(seeds.begin(), seeds.end(), reader.groups()[0].seed), seeds.end());
  EXPECT_EQ(record.at("groups").get<std::vector<std::string>>(), std::vector<std::string>{groups});

  // `explain` draws a model's occlusion maps of a group (the fixture's model: the one-epoch model
  // above scores every candidate 0): both cameras it sees, each map's base the candidate's score,
  // and hiding some part of a frame moves the score.
  r = cli("explain " + groups + " --group 3 --scorer learned --set scorer.model=" + kModel +
          " --patch 16 --stride 16 --out " + dir + "/explain");
  ASSERT_EQ(r.code, 0) << r.output;
  {
    std::ifstream jf(dir + "/explain/group_3.json");
    const nlohmann::json j = nlohmann::json::parse(jf);
    std::map<int, double> score;
    for (const auto& c : j.at("candidates")) score[c.at("candidate").get<int>()] = c.at("score").get<double>();
    ASSERT_EQ(score.size(), 28u);
    std::set<std::string> cameras;
    double largest = 0;
    for (const auto& m : j.at("maps")) {
      cameras.insert(m.at("camera").get<std::string>());
      // The map's base is the candidate scored alone, the table's score the candidate in its batch of
      // 28: the same up to float rounding.
      EXPECT_NEAR(m.at("base").get<double>(), score.at(m.at("candidate").get<int>()), 1e-5);
      ASSERT_EQ(m.at("drop").size(), 16u);
      for (const auto& d : m.at("drop")) largest = std::max(largest, std::abs(d.get<double>()));
    }
    EXPECT_EQ(cameras, (std::set<std::string>{"exterior", "wrist"}));
    EXPECT_GT(largest, 0.0);
    EXPECT_TRUE(fs::exists(dir + "/explain/group_3.png"));
    // The recording says where each candidate's exterior frame shows the object: the map's
    // strongest patch on it is ranked among the scored patches, or not at all.
    for (const auto& m : j.at("maps")) {
      if (m.at("camera") != "exterior") continue;
      const auto& object = m.at("object_region");
      ASSERT_FALSE(object.is_null()) << m.dump();
      EXPECT_GT(object.at("patches").get<int>(), 0) << object.dump();
      if (!object.at("best_rank").is_null()) {
        EXPECT_LE(object.at("best_rank").get<int>(), 16) << object.dump();
      }
    }
  }
  // experiments/steer/occlusion_stats.py counts those maps: a row per camera and body, the maps of
  // the three candidates drawn.
  r = shell("/usr/bin/python3 " + std::string(DR_SOURCE_DIR) + "/experiments/steer/occlusion_stats.py " + dir +
            "/explain --json " + dir + "/occlusion.json");
  ASSERT_EQ(r.code, 0) << r.output;
  {
    std::ifstream jf(dir + "/occlusion.json");
    const nlohmann::json j = nlohmann::json::parse(jf);
    std::set<std::string> rows;
    for (const auto& row : j.at("rows")) {
      rows.insert(row.at("camera").get<std::string>() + "/" + row.at("body").get<std::string>());
      EXPECT_EQ(row.at("groups").get<int>(), 1) << row.dump();
      EXPECT_GE(row.at("maps").get<int>(), 1) << row.dump();
      EXPECT_LE(row.at("top").get<int>(), row.at("maps").get<int>()) << row.dump();
    }
    EXPECT_TRUE(rows.count("exterior/object") && rows.count("exterior/container")) << j.dump();
  }

  // Steering the model through the scenes it was trained on is refused; another mpc.seed passes
  // the check (the episodes are not run here: --set mpc.seed=... with a scorer would take minutes).
  r = cli("mpc " + mpc_args + "--scorer learned --set scorer.model=" + model + " --out " + dir + "/mpc2");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("the MPC episodes of"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(training set of " + model + ")"), std::string::npos) << r.output;

  // A model fine-tuned from it without the groups was still trained on their scenes: its record
  // inherits them, and it is refused on them too.
  const std::string tuned = dir + "/tuned.pt";
  r = cli("train " + kDataset + " --out " + tuned + " --epochs 1 --set trainer.size=64 --set trainer.epoch_samples=64 " +
          "--set trainer.init=" + model);
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream tuned_in(tuned + ".json");
  const nlohmann::json tuned_record = nlohmann::json::parse(tuned_in);
  EXPECT_EQ(tuned_record.at("init").get<std::string>(), model);
  EXPECT_EQ(tuned_record.at("train_groups").get<int>(), 0);
  const auto tuned_seeds = tuned_record.at("scene_seeds").get<std::vector<std::uint64_t>>();
  EXPECT_NE(std::find(tuned_seeds.begin(), tuned_seeds.end(), reader.groups()[0].seed), tuned_seeds.end());
  r = cli("mpc " + mpc_args + "--scorer learned --set scorer.model=" + tuned + " --out " + dir + "/mpc3");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("(training set of " + tuned + ")"), std::string::npos) << r.output;

  // Groups of another history than the trainer's.
  r = cli(train_args(dir + "/other.pt") + " --history 1");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(groups + ": its groups hold cameras exterior+wrist, history 2"), std::string::npos) << r.output;
  // Not a group file.
  r = cli("train " + kDataset + " --groups " + kModel + " --out " + dir + "/x.pt --epochs 1");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("is not a candidate-group file"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace densereward
