#include "core/training/training_data.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/common/errors.h"
#include "core/common/seed_hash.h"
#include "core/dataset/candidate_groups.h"
#include "core/dataset/episode_split.h"
#include "core/dataset/scene_overlap.h"

namespace densereward {
namespace {

std::string joined(const std::set<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s.empty() ? "none" : s;
}

// A stable per-episode number for the validation draw.
std::uint64_t draw(std::uint64_t seed, int index) {
  return mix64(seed * kGoldenGamma + static_cast<std::uint64_t>(index) + 0x632be59bd9b4e019ULL);
}

}  // namespace

std::vector<FrameState> frame_states(const EpisodeSummary& e) {
  std::vector<FrameState> out(static_cast<size_t>(e.frames));
  const double rest = e.object_positions.empty() ? 0.0 : e.object_positions.front().z();
  for (size_t t = 0; t < out.size(); ++t) {
    FrameState& s = out[t];
    s.phase = t < e.phases.size() ? e.phases[t] : 0;
    if (t < e.ee_positions.size() && t < e.object_positions.size()) {
      s.ee_object_distance = static_cast<float>((e.ee_positions[t] - e.object_positions[t]).norm());
      s.object_height = static_cast<float>(e.object_positions[t].z() - rest);
    }
    if (t < e.gripper.size()) s.gripper_opening = e.gripper[t];
  }
  return out;
}

TrainingDataSummary feed_trainer(const DatasetReader& data, RewardTrainer& trainer, const TrainingSelection& sel,
                                 const std::function<void(int, int)>& loaded) {
  if (sel.split != "train" && sel.split != "all")
    throw ConfigError("--split must be train or all for training, not '" + sel.split + "'");
  const std::vector<int> chosen = split_indices(data, SplitOptions{sel.split, sel.split_seed, sel.test_fraction});
  const std::set<int> on_side(chosen.begin(), chosen.end());

  std::set<std::string> in_dataset, on_train_side;
  for (const EpisodeSummary& e : data.episodes()) {
    in_dataset.insert(e.failure_mode);
    if (on_side.count(e.index)) on_train_side.insert(e.failure_mode);
  }
  for (const std::string& m : sel.modes) {
    if (!in_dataset.count(m))
      throw ConfigError(data.dir() + ": the dataset has no episodes of mode '" + m + "' (--modes); it has: " +
                        joined(in_dataset));
    if (!on_train_side.count(m))
      throw ConfigError(data.dir() + ": every episode of mode '" + m + "' is on the test side of split.json; " +
                        "generate more episodes of it or train with --split all");
  }
  const std::set<std::string> wanted(sel.modes.begin(), sel.modes.end());

  // Per mode, the episodes in their draw order; the first share of each goes to validation.
  std::map<std::string, std::vector<const EpisodeSummary*>> by_mode;
  for (const EpisodeSummary& e : data.episodes())
    if (on_side.count(e.index) && (wanted.empty() || wanted.count(e.failure_mode))) by_mode[e.failure_mode].push_back(&e);
  // Validation: a share of all the episodes (at least one from five on), drawn from the modes in
  // turn so that each mode gives its share.
  std::set<int> validation;
  size_t total = 0;
  for (auto& [mode, list] : by_mode) {
    std::sort(list.begin(), list.end(), [&](const EpisodeSummary* a, const EpisodeSummary* b) {
      return draw(sel.split_seed, a->index) < draw(sel.split_seed, b->index);
    });
    if (sel.episodes_per_mode > 0 && list.size() > static_cast<size_t>(sel.episodes_per_mode))
      list.resize(static_cast<size_t>(sel.episodes_per_mode));
    total += list.size();
  }
  size_t n = static_cast<size_t>(sel.validation_fraction * static_cast<double>(total) + 0.5);
  if (n == 0 && total >= 5 && sel.validation_fraction > 0) n = 1;
  for (size_t round = 0; validation.size() < n; ++round) {
    bool any = false;
    for (auto& [mode, list] : by_mode)
      if (round + 1 < list.size() && validation.size() < n) {  // a mode keeps one episode to train on
        validation.insert(list[round]->index);
        any = true;
      }
    if (!any) break;
  }

  std::vector<const EpisodeSummary*> feed;
  for (const auto& [mode, list] : by_mode) feed.insert(feed.end(), list.begin(), list.end());
  std::sort(feed.begin(), feed.end(), [](const EpisodeSummary* a, const EpisodeSummary* b) { return a->index < b->index; });
  if (feed.empty()) throw ConfigError(data.dir() + ": no episodes to train on (split '" + sel.split + "')");
  if (sel.split == "train") {
    std::vector<int> fed;
    for (const EpisodeSummary* e : feed) fed.push_back(e->index);
    const std::vector<int> test = split_indices(data, SplitOptions{"test", sel.split_seed, sel.test_fraction});
    refuse_shared_scenes(scene_set(data, "training side", &fed), scene_set(data, "test side of split.json", &test));
  }

  TrainingDataSummary summary;
  int k = 0;
  // The trainer's cameras, or the one chosen; the first is the one `frames` holds.
  std::vector<std::string> cameras = trainer.cameras();
  if (cameras.empty()) cameras.push_back(sel.camera);
  for (const EpisodeSummary* e : feed) {
    std::vector<std::vector<Image>> frames;
    std::vector<std::vector<ImageView>> views;
    for (const std::string& camera : cameras) {
      if (std::find(e->cameras.begin(), e->cameras.end(), camera) == e->cameras.end())
        throw ConfigError(data.dir() + ": episode " + e->group + " has no camera '" + camera + "' (" +
                          (trainer.cameras().empty() ? "--camera" : "the trainer's cameras") + ")");
      frames.push_back(data.images(*e, camera));
      views.emplace_back();
      for (const Image& f : frames.back()) views.back().push_back(f.view());
    }
    const std::vector<FrameState> states = frame_states(*e);
    TrainingEpisode te;
    te.instruction = e->instruction;
    te.failure_mode = e->failure_mode;
    te.source = e->source;
    te.frames = views[0];
    for (size_t c = 1; c < views.size(); ++c) te.more_frames.push_back(views[c]);
    te.states = states;
    te.frame_dt = e->frame_dt;
    te.rewards = e->rewards;
    te.validation = validation.count(e->index) > 0;
    summary.seeds.push_back(e->seed);
    const Status s = trainer.add_episode(te);
    if (!s) throw RunError(e->shard + " " + e->group + ": the trainer refuses the episode: " + s.message());
    if (te.validation) {
      ++summary.validation_episodes;
      summary.validation_frames += static_cast<long>(e->frames);
    } else {
      ++summary.train_episodes;
      summary.train_frames += static_cast<long>(e->frames);
      ++summary.episodes_per_mode[e->failure_mode];
    }
    if (loaded) loaded(++k, static_cast<int>(feed.size()));
  }
  return summary;
}

void feed_groups(const std::vector<std::string>& files, RewardTrainer& trainer, std::uint64_t split_seed,
                 double validation_fraction, const SceneSet* test, TrainingDataSummary& summary) {
  for (const std::string& file : files) {
    const CandidateGroupReader groups(file);
    const GroupShape& shape = groups.shape();
    // What the trainer sees, in the file's terms (a trainer without cameras takes the file's).
    GroupShape sees{trainer.cameras(), trainer.history_length(), trainer.history_stride(), shape.size};
    if (sees.cameras.empty()) sees.cameras = shape.cameras;
    if (sees.cameras != shape.cameras || sees.history != shape.history ||
        std::abs(sees.history_stride - shape.history_stride) > 1e-9)
      throw ConfigError(file + ": its groups hold " + shape.describe() + "; the trainer sees " + sees.describe() +
                        " (record them with mpc.record_* set to the trainer's keys)");
    SceneSet scenes{file + " (candidate groups)", {}, {}};
    for (const CandidateGroup& g : groups.groups()) {
      scenes.seeds.push_back(g.seed);
      scenes.episodes.push_back(g.task + " episode " + std::to_string(g.episode));
    }
    if (test != nullptr) refuse_shared_scenes(scenes, *test);
    const std::set<std::uint64_t> kept(summary.seeds.begin(), summary.seeds.end());
    for (std::uint64_t seed : std::set<std::uint64_t>(scenes.seeds.begin(), scenes.seeds.end()))
      if (!kept.count(seed)) summary.seeds.push_back(seed);
    // Validation: a share of the scenes (a scene is a seed and a task; all its groups together, of
    // every row that chose there), at least one from five on, drawn by hashing.
    auto scene_draw = [&](const CandidateGroup& g) {
      return mix64(g.seed ^ (split_seed * kGoldenGamma + 0x5bd1e995ULL) ^ mix64(fnv1a64(g.task)));
    };
    std::vector<std::uint64_t> draws;
    for (const CandidateGroup& g : groups.groups()) draws.push_back(scene_draw(g));
    std::sort(draws.begin(), draws.end());
    draws.erase(std::unique(draws.begin(), draws.end()), draws.end());
    size_t held = static_cast<size_t>(validation_fraction * static_cast<double>(draws.size()) + 0.5);
    if (held == 0 && draws.size() >= 5 && validation_fraction > 0) held = 1;
    const std::set<std::uint64_t> validation(draws.begin(), draws.begin() + static_cast<long>(std::min(held, draws.size())));
    for (size_t k = 0; k < groups.groups().size(); ++k) {
      const CandidateGroup& g = groups.groups()[k];
      const std::vector<std::vector<Image>> frames = groups.frames(k);
      TrainingGroup tg;
      tg.instruction = g.instruction;
      tg.source = groups.source();
      tg.cameras = shape.cameras;
      tg.history = shape.history;
      tg.history_stride = shape.history_stride;
      for (const auto& candidate : frames) {
        auto& views = tg.frames.emplace_back();
        for (const Image& im : candidate) views.push_back(im.view());
      }
      tg.labels = g.labels;
      tg.distances = g.distances;
      tg.validation = validation.count(scene_draw(g)) > 0;
      if (const Status st = trainer.add_group(tg); !st)
        throw RunError(file + " group " + std::to_string(k) + ": the trainer refuses it: " + st.message());
      ++(tg.validation ? summary.validation_groups : summary.train_groups);
    }
  }
}

}  // namespace densereward
