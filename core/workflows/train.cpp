#include "core/workflows/train.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include <yaml-cpp/yaml.h>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/common/json.h"
#include "core/dataset/episode_split.h"
#include "core/dataset/hdf5_reader.h"

namespace densereward {
namespace {

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

}  // namespace

void write_training_record(const std::string& path, const std::string& dataset, const std::string& trainer_name,
                           const RewardTrainer& trainer, const TrainOutcome& t) {
  const TrainingResult& r = t.result;
  const Json j = {{"dataset", dataset},
                  {"trainer", trainer_name},
                  {"history", trainer.history_length()},
                  {"history_stride_s", trainer.history_stride()},
                  {"cameras", trainer.cameras()},
                  {"train_episodes", t.data.train_episodes},
                  {"train_frames", t.data.train_frames},
                  {"validation_episodes", t.data.validation_episodes},
                  {"validation_frames", t.data.validation_frames},
                  {"episodes_per_mode", t.data.episodes_per_mode},
                  {"epochs", r.epochs_done},
                  {"resumed_at_epoch", r.resumed_at_epoch},
                  {"epoch_loss", r.epoch_loss},
                  {"epoch_val_mae", r.epoch_val_mae},
                  {"epoch_val_rank", r.epoch_val_rank},
                  {"groups", t.groups},
                  {"train_groups", t.data.train_groups},
                  {"validation_groups", t.data.validation_groups},
                  {"best_epoch", r.best_epoch},
                  {"train_samples_per_epoch", r.train_samples},
                  {"seconds", r.seconds},
                  {"samples_per_second", r.samples_per_second},
                  {"peak_rss_mb", t.peak_rss_mb},
                  {"init", t.init},
                  {"scene_seeds", t.data.seeds}};
  write_file_atomic(path, json_text(j, 2) + "\n");
}

TrainOutcome read_training_record(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw RunError("cannot read '" + path + "'");
  TrainOutcome t;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    t.data.train_episodes = j.at("train_episodes");
    t.data.train_frames = j.at("train_frames");
    t.data.validation_episodes = j.at("validation_episodes");
    t.data.validation_frames = j.at("validation_frames");
    t.data.episodes_per_mode = j.at("episodes_per_mode").get<std::map<std::string, int>>();
    t.result.epochs_done = j.at("epochs");
    t.result.resumed_at_epoch = j.at("resumed_at_epoch");
    t.result.epoch_loss = j.at("epoch_loss").get<std::vector<double>>();
    t.result.epoch_val_mae = j.at("epoch_val_mae").get<std::vector<double>>();
    t.result.epoch_val_rank = j.value("epoch_val_rank", std::vector<double>{});
    t.groups = j.value("groups", std::vector<std::string>{});
    t.data.train_groups = j.value("train_groups", 0);
    t.data.validation_groups = j.value("validation_groups", 0);
    // Records written before best_epoch was kept: the trainer chose the lowest validation MAE.
    const auto& val = t.result.epoch_val_mae;
    const int lowest = val.empty() ? 0 : static_cast<int>(std::min_element(val.begin(), val.end()) - val.begin()) + 1;
    t.result.best_epoch = j.value("best_epoch", lowest);
    t.result.train_samples = j.at("train_samples_per_epoch");
    t.result.seconds = j.at("seconds");
    t.result.samples_per_second = j.at("samples_per_second");
    t.peak_rss_mb = j.at("peak_rss_mb");
    t.dataset = j.value("dataset", "");
    t.init = j.value("init", "");
    // Records written before seeds were kept have none: nothing to compare a test set with.
    t.data.seeds = j.value("scene_seeds", std::vector<std::uint64_t>{});
  } catch (const nlohmann::json::exception& e) {
    throw RunError(path + ": not a training record: " + e.what());
  }
  return t;
}

std::optional<SceneSet> training_scenes(const std::string& model) {
  const std::string record = model + ".json";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(record, ec)) return std::nullopt;
  const TrainOutcome t = read_training_record(record);
  if (t.data.seeds.empty()) return std::nullopt;
  return SceneSet{(t.dataset.empty() ? std::string("the dataset") : t.dataset) + " (training set of " + model + ")",
                  t.data.seeds, {}};
}

void refuse_models_trained_on(const Context& ctx, const SceneSet& scenes) {
  std::vector<std::string> models;
  for (const Override& o : ctx.overrides()) {
    if (o.path == "scorer.model") models.push_back(o.value);
    if (o.path != "scorer.ensemble") continue;
    try {
      for (const YAML::Node& n : YAML::Load(o.value)) models.push_back(n.as<std::string>());
    } catch (const YAML::Exception& e) {
      throw ConfigError("--set " + o.text() + ": scorer.ensemble is a list of model files ([a.pt, b.pt]): " + e.msg);
    }
  }
  for (const std::string& m : models)
    if (const auto trained = training_scenes(m)) refuse_shared_scenes(*trained, scenes);
}

void inherit_start_model(const Params& trainer_params, TrainOutcome& outcome) {
  if (!trainer_params.has("init")) return;
  outcome.init = trainer_params.get_string("init");
  if (outcome.init.empty()) return;
  const std::optional<SceneSet> start = training_scenes(outcome.init);
  if (!start) {
    std::fprintf(stderr, "train: the start model '%s' has no training record with its scenes; "
                 "the scenes it was trained on cannot be checked against test sets\n", outcome.init.c_str());
    return;
  }
  std::vector<std::uint64_t>& seeds = outcome.data.seeds;
  const std::set<std::uint64_t> have(seeds.begin(), seeds.end());
  for (std::uint64_t s : std::set<std::uint64_t>(start->seeds.begin(), start->seeds.end()))
    if (!have.count(s)) seeds.push_back(s);
}

TrainOutcome train_model(Context& ctx, RewardTrainer& trainer, const std::string& dataset,
                         const TrainingSelection& selection, const std::string& model, const std::string& checkpoints,
                         bool resume, bool quiet) {
  DatasetReader data(dataset);
  const bool tty = ::isatty(STDERR_FILENO) != 0 && !quiet;
  TrainOutcome outcome;
  outcome.data = feed_trainer(data, trainer, selection, [&](int k, int n) {
    if (tty) std::fprintf(stderr, "\rloading episodes %d/%d   ", k, n);
  });
  if (tty) std::fprintf(stderr, "\n");
  if (!selection.groups.empty()) {
    std::optional<SceneSet> test;
    if (selection.split == "train") {
      const std::vector<int> side = split_indices(data, SplitOptions{"test", selection.split_seed, selection.test_fraction});
      test = scene_set(data, "test side of split.json", &side);
    }
    feed_groups(selection.groups, trainer, selection.split_seed, selection.validation_fraction,
                test ? &*test : nullptr, outcome.data);
    std::fprintf(stderr, "candidate groups: %d to train on, %d to validate on\n", outcome.data.train_groups,
                 outcome.data.validation_groups);
  }
  const auto& d = outcome.data;
  std::fprintf(stderr, "training on %d episodes (%ld frames), validating on %d (%ld frames); history %d, stride %g s\n",
               d.train_episodes, d.train_frames, d.validation_episodes, d.validation_frames, trainer.history_length(),
               trainer.history_stride());
  TrainingJob job;
  job.model_path = model;
  job.checkpoint_dir = checkpoints;
  job.resume = resume;
  job.stop = ctx.stop;
  job.progress = [&](const TrainingProgress& p) {
    if (quiet && !p.epoch_done) return;
    const int width = 24;
    const int filled = p.samples_per_epoch ? static_cast<int>(width * p.samples / p.samples_per_epoch) : width;
    char val[64] = "  –  ";
    if (p.val_mae >= 0) std::snprintf(val, sizeof(val), "%.4f", p.val_mae);
    if (p.val_rank >= 0) std::snprintf(val + std::strlen(val), sizeof(val) - std::strlen(val), "  val order %.3f", p.val_rank);
    std::fprintf(stderr, "%sepoch %d/%d [%s%s] %ld/%ld  loss %.5f  val MAE %s  %.0f samples/s%s", tty ? "\r" : "",
                 p.epoch, p.epochs, std::string(static_cast<size_t>(filled), '#').c_str(),
                 std::string(static_cast<size_t>(width - filled), '.').c_str(), p.samples, p.samples_per_epoch, p.loss,
                 val, p.samples_per_second, tty && !p.epoch_done ? "   " : "\n");
    std::fflush(stderr);
  };
  Result<TrainingResult> r = trainer.train(job);
  if (!r) throw RunError("training failed: " + r.message());
  outcome.result = *r;
  outcome.groups = selection.groups;
  outcome.peak_rss_mb = peak_rss_mb();
  return outcome;
}

TrainOutcome train(Context& ctx, const TrainRequest& o) {
  if (o.out.empty()) throw ConfigError("train needs --out MODEL");
  std::vector<Override> extra;
  if (o.history >= 0) extra.push_back({"trainer.history", std::to_string(o.history)});
  if (o.epochs > 0) extra.push_back({"trainer.epochs", std::to_string(o.epochs)});
  Params params;
  auto trainer = ctx.make_trainer(o.trainer, extra, &params);
  const std::string checkpoints = o.checkpoints.empty() ? o.out + ".checkpoints" : o.checkpoints;
  TrainOutcome t = train_model(ctx, *trainer, o.dataset, o.selection, o.out, checkpoints, o.resume, false);
  inherit_start_model(params, t);
  if (!t.result.stopped) write_training_record(o.out + ".json", o.dataset, o.trainer, *trainer, t);
  return t;
}

}  // namespace densereward
