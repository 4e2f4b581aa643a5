#include "learned_trainer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <regex>
#include <sstream>

#include "reward_net.h"

namespace fs = std::filesystem;

namespace densereward::learned {
namespace {

std::string join(const std::vector<double>& v) {
  std::ostringstream os;
  os.precision(17);
  for (size_t i = 0; i < v.size(); ++i) os << (i ? "," : "") << v[i];
  return os.str();
}

std::vector<double> split_doubles(const std::string& s) {
  std::vector<double> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(std::stod(item));
  return out;
}

// Fisher-Yates with the generator's raw output, so the order is the same with any standard library
// (std::shuffle's and the distributions' algorithms are implementation-defined).
void shuffle(std::vector<std::size_t>& v, std::mt19937_64& rng) {
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng() % i]);
}

// The checkpoints of a directory, by epoch.
std::map<int, fs::path> checkpoints(const std::string& dir) {
  std::map<int, fs::path> out;
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) return out;
  static const std::regex name(R"(epoch_(\d+)\.pt)");
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    std::smatch m;
    const std::string file = entry.path().filename().string();
    if (std::regex_match(file, m, name)) out[std::stoi(m[1].str())] = entry.path();
  }
  return out;
}

// One resized frame (S x S x 3 bytes) as planes into `dst`, moved by (dx, dy) with its border
// pixels repeated and brightened by `gain`.
void put_frame(const std::uint8_t* px, int S, float* dst, int dx, int dy, float gain) {
  if (dx == 0 && dy == 0 && gain == 1.0f) {
    reward_inputs::planes_from_resized(px, S, dst);
    return;
  }
  for (int y = 0; y < S; ++y) {
    const int sy = std::clamp(y - dy, 0, S - 1);
    for (int x = 0; x < S; ++x) {
      const int sx = std::clamp(x - dx, 0, S - 1);
      const std::uint8_t* p = px + (static_cast<size_t>(sy) * S + static_cast<size_t>(sx)) * 3;
      for (int c = 0; c < 3; ++c) dst[c * S * S + y * S + x] = std::min(1.0f, gain * static_cast<float>(p[c]) / 255.0f) - 0.5f;
    }
  }
}

}  // namespace

ParamList LearnedTrainer::declare_params() {
  return {param_string("arch", "v2", "network (reward_net.h): v2, or v1 (the first release's, one camera)"),
          param_int("history", 2, 0, 3, "history frames before the current one (the paper's H)"),
          param_double("history_stride", kDefaultHistoryStride, 0.001, 60.0, "seconds between history frames"),
          param_strings("cameras", {}, "cameras the model sees, in order (empty: v2 exterior and wrist; v1 the one --camera names)"),
          param_int("size", 0, 0, 256, "side of the square input frames (px; a multiple of 16; 0: v2 96, v1 64)"),
          param_int("text_dim", 64, 8, 4096, "hashed instruction features"),
          param_int("epochs", 8, 1, 10000, "passes over the training samples"),
          param_int("batch", 64, 1, 4096, "samples per optimiser step"),
          param_double("learning_rate", 1e-3, 1e-6, 1.0, "AdamW's step size"),
          param_double("weight_decay", 1e-4, 0.0, 1.0, "AdamW's decoupled weight decay"),
          param_double("dropout", 0.2, 0.0, 0.9, "dropout on the image features while training"),
          param_int("shift", 3, 0, 64, "largest random shift of the frames in training (px at the input size)"),
          param_double("brightness", 0.1, 0.0, 0.9, "largest random brightness change in training (fraction)"),
          param_double("aux_weight", 0.1, 0.0, 100.0, "v2: weight of the auxiliary state targets in the loss"),
          param_string("schedule", "cosine", "learning rate: cosine (warm-up, then cosine decay to 0) or constant"),
          param_double("warmup", 0.05, 0.0, 0.5, "share of the optimiser steps the cosine schedule warms up over"),
          param_int("epoch_samples", 0, 0, {}, "samples drawn per epoch (0: every training frame once)"),
          param_int("group_batch", 4, 0, 256, "candidate groups per optimiser step, when there are any (0: none)"),
          param_int("group_candidates", 8, 2, 1024, "candidates drawn from each of those groups"),
          param_double("rank_weight", 1.0, 0.0, 1000.0, "weight of the pairwise ranking loss over a group's candidates"),
          param_double("rank_gap", 0.002, 0.0, 1.0, "label difference below which two candidates are not ranked"),
          param_double("rank_temperature", 0.01, 1e-4, 1.0, "softness of the ranking loss's hinge (reward units)"),
          param_double("rank_tie_slope", 0.0, 0.0, 100.0,
                       "the ranking loss orders a group's candidates labelled 0 (their labels tie) by their distance "
                       "to the object, -slope x (metres farther than the closest of them) (0: not at all; the reach's "
                       "label falls 0.2 / start distance per metre, about 0.4)"),
          param_int("seed", 0, 0, {}, "seed of the initial weights and of the sample order"),
          param_string("init", "",
                       "a model file to start from instead of seeded random weights (e.g. the previous DAgger "
                       "round's); its architecture and inputs must be this training's"),
          param_int("threads", 1, 1, 256, "CPU threads libtorch may use")};
}

LearnedTrainer::LearnedTrainer(const Params& p)
    : arch_(p.get_string("arch")),
      schedule_(p.get_string("schedule")),
      epochs_(static_cast<int>(p.get_int("epochs"))),
      batch_(static_cast<int>(p.get_int("batch"))),
      threads_(static_cast<int>(p.get_int("threads"))),
      shift_(static_cast<int>(p.get_int("shift"))),
      epoch_samples_(static_cast<long>(p.get_int("epoch_samples"))),
      learning_rate_(p.get_double("learning_rate")),
      weight_decay_(p.get_double("weight_decay")),
      dropout_(p.get_double("dropout")),
      brightness_(p.get_double("brightness")),
      aux_weight_(p.get_double("aux_weight")),
      warmup_(p.get_double("warmup")),
      group_batch_(static_cast<int>(p.get_int("group_batch"))),
      group_candidates_(static_cast<int>(p.get_int("group_candidates"))),
      rank_weight_(p.get_double("rank_weight")),
      rank_gap_(p.get_double("rank_gap")),
      rank_temperature_(p.get_double("rank_temperature")),
      rank_tie_slope_(p.get_double("rank_tie_slope")),
      seed_(static_cast<std::uint64_t>(p.get_int("seed"))),
      init_(p.get_string("init")) {
  if (arch_ != "v1" && arch_ != "v2") throw std::invalid_argument("arch: '" + arch_ + "' is neither v1 nor v2");
  if (schedule_ != "cosine" && schedule_ != "constant")
    throw std::invalid_argument("schedule: '" + schedule_ + "' is neither cosine nor constant");
  spec_.history = static_cast<int>(p.get_int("history"));
  spec_.stride = p.get_double("history_stride");
  spec_.size = static_cast<int>(p.get_int("size"));
  if (spec_.size == 0) spec_.size = arch_ == "v2" ? 96 : 64;
  spec_.text_dim = static_cast<int>(p.get_int("text_dim"));
  spec_.cameras = p.get_strings("cameras");
  if (spec_.cameras.empty() && arch_ == "v2") spec_.cameras = {"exterior", "wrist"};
  if (arch_ == "v1" && spec_.cameras.size() > 1)
    throw std::invalid_argument("cameras: architecture v1 sees one camera, not " + std::to_string(spec_.cameras.size()));
  try {
    check_spec(spec_);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("size: ") + e.what());
  }
  std::error_code ec;
  if (!init_.empty() && !fs::is_regular_file(init_, ec))
    throw std::invalid_argument("init: the model file '" + init_ + "' does not exist");
}

LearnedTrainer::~LearnedTrainer() = default;

Status LearnedTrainer::add_episode(const TrainingEpisode& e) {
  if (e.frames.size() != e.rewards.size())
    return Status::error("episode has " + std::to_string(e.frames.size()) + " frames but " +
                         std::to_string(e.rewards.size()) + " reward labels");
  if (e.frames.empty()) return Status::error("episode has no frames");
  if (static_cast<int>(e.more_frames.size()) + 1 < spec_.views())
    return Status::error("the model sees " + std::to_string(spec_.views()) + " cameras; the episode has " +
                         std::to_string(e.more_frames.size() + 1));
  for (const auto& more : e.more_frames)
    if (more.size() != e.frames.size())
      return Status::error("a camera has " + std::to_string(more.size()) + " frames, the first " +
                           std::to_string(e.frames.size()));
  if (!e.states.empty() && e.states.size() != e.frames.size())
    return Status::error("episode has " + std::to_string(e.frames.size()) + " frames but " +
                         std::to_string(e.states.size()) + " states");
  if (!(e.frame_dt > 0)) return Status::error("episode has no frame interval (frame_dt)");
  Episode ep;
  ep.validation = e.validation;
  ep.rewards.assign(e.rewards.begin(), e.rewards.end());
  ep.states.assign(e.states.begin(), e.states.end());
  ep.text = reward_inputs::instruction_features(e.instruction, spec_.text_dim);
  ep.frames = static_cast<int>(e.frames.size());
  ep.times = frame_times(e.frames.size(), e.frame_dt);
  const size_t per = static_cast<size_t>(spec_.size) * spec_.size * 3;
  ep.pixels.resize(per * e.frames.size() * static_cast<size_t>(spec_.views()));
  for (int v = 0; v < spec_.views(); ++v) {
    const std::span<const ImageView> frames = v == 0 ? e.frames : e.more_frames[static_cast<size_t>(v - 1)];
    for (size_t t = 0; t < frames.size(); ++t) {
      const ImageView& f = frames[t];
      if (f.empty() || f.channels != 3) return Status::error("frame " + std::to_string(t) + " is not an RGB image");
      const auto small = reward_inputs::resize_frame(f, spec_.size);
      std::copy(small.begin(), small.end(),
                ep.pixels.begin() + static_cast<long>((static_cast<size_t>(v) * frames.size() + t) * per));
    }
  }
  const int index = static_cast<int>(episodes_.size());
  for (int t = 0; t < static_cast<int>(e.frames.size()); ++t) (e.validation ? validation_ : train_).push_back({index, t});
  episodes_.push_back(std::move(ep));
  return Status::ok();
}

Status LearnedTrainer::add_group(const TrainingGroup& g) {
  auto names = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& n : v) s += (s.empty() ? "" : "+") + n;
    return s.empty() ? std::string("(the caller's)") : s;
  };
  if (g.history != spec_.history || std::abs(g.history_stride - spec_.stride) > 1e-9 ||
      (!spec_.cameras.empty() && g.cameras != spec_.cameras) || (spec_.cameras.empty() && g.cameras.size() != 1))
    return Status::error("the group's frames are history " + std::to_string(g.history) + ", stride " +
                         std::to_string(g.history_stride) + " s, cameras " + names(g.cameras) + "; the model sees " +
                         spec_.describe());
  if (g.frames.size() != g.labels.size() || g.frames.size() < 2)
    return Status::error("a group needs two or more candidates, each with a label (it has " +
                         std::to_string(g.frames.size()) + " and " + std::to_string(g.labels.size()) + " labels)");
  const size_t F = static_cast<size_t>(spec_.views() * (spec_.history + 1));
  const size_t per = static_cast<size_t>(spec_.size) * spec_.size * 3;
  Group out;
  out.validation = g.validation;
  out.labels.assign(g.labels.begin(), g.labels.end());
  if (!g.distances.empty() && g.distances.size() != g.labels.size())
    return Status::error("a group has " + std::to_string(g.labels.size()) + " labels and " +
                         std::to_string(g.distances.size()) + " distances");
  out.rank_keys = rank_keys(g.labels, g.distances, rank_tie_slope_);
  out.text = reward_inputs::instruction_features(g.instruction, spec_.text_dim);
  std::vector<std::vector<std::uint8_t>> small;
  small.reserve(g.frames.size() * F);
  for (size_t c = 0; c < g.frames.size(); ++c) {
    if (g.frames[c].size() != F)
      return Status::error("candidate " + std::to_string(c) + " has " + std::to_string(g.frames[c].size()) +
                           " frames, not " + std::to_string(F));
    for (const ImageView& f : g.frames[c]) {
      if (f.empty() || f.channels != 3) return Status::error("a frame of candidate " + std::to_string(c) + " is not RGB");
      small.push_back(reward_inputs::resize_frame(f, spec_.size));
    }
  }
  out.frames = GroupFrames(small, F, per);
  (g.validation ? validation_groups_ : train_groups_).push_back(static_cast<int>(groups_.size()));
  groups_.push_back(std::move(out));
  return Status::ok();
}

void LearnedTrainer::fill_group(const Group& g, const std::vector<int>& picks, float* frames, float* text,
                                float* labels, float* keys, int dx, int dy, float gain) const {
  const int S = spec_.size;
  const long plane = 3L * S * S;
  const size_t F = static_cast<size_t>(spec_.channels() / 3);
  for (size_t i = 0; i < picks.size(); ++i) {
    for (size_t f = 0; f < F; ++f)
      put_frame(g.frames.frame(static_cast<size_t>(picks[i]), f), S, frames + (static_cast<long>(i * F + f)) * plane, dx,
                dy, gain);
    std::copy(g.text.begin(), g.text.end(), text + static_cast<long>(i) * spec_.text_dim);
    labels[i] = g.labels[static_cast<size_t>(picks[i])];
    if (keys != nullptr) keys[i] = g.rank_keys[static_cast<size_t>(picks[i])];
  }
}

double LearnedTrainer::rate_at(long step, long total) const {
  if (schedule_ == "constant" || total <= 0) return learning_rate_;
  const double warm = warmup_ * static_cast<double>(total);
  if (static_cast<double>(step) < warm) return learning_rate_ * (static_cast<double>(step) + 1.0) / warm;
  const double f = (static_cast<double>(step) - warm) / std::max(1.0, static_cast<double>(total) - warm);
  return learning_rate_ * 0.5 * (1.0 + std::cos(M_PI * std::min(1.0, f)));
}

void LearnedTrainer::fill(const std::vector<Sample>& samples, size_t begin, size_t end, float* frames, float* text,
                          float* labels, float* aux, std::mt19937_64* augment) const {
  const int S = spec_.size;
  const long plane = 3L * S * S;
  const size_t per = static_cast<size_t>(plane);
  for (size_t i = begin; i < end; ++i) {
    const Sample& s = samples[i];
    const Episode& ep = episodes_[static_cast<size_t>(s.episode)];
    std::vector<size_t> picked = history_frames(ep.times, static_cast<size_t>(s.frame), spec_.history, spec_.stride);
    picked.push_back(static_cast<size_t>(s.frame));
    float* out = frames + static_cast<long>(i - begin) * spec_.channels() * S * S;
    int dx = 0, dy = 0;
    float gain = 1.0f;
    if (augment != nullptr) {  // the raw generator output, for the same draws with any library
      const auto span = static_cast<std::uint64_t>(2 * shift_ + 1);
      dx = static_cast<int>((*augment)() % span) - shift_;
      dy = static_cast<int>((*augment)() % span) - shift_;
      gain = static_cast<float>(1.0 + brightness_ * (2.0 * static_cast<double>((*augment)() >> 11) * 0x1.0p-53 - 1.0));
    }
    for (size_t slot = 0; slot < picked.size() * static_cast<size_t>(spec_.views()); ++slot) {
      const size_t view = slot / picked.size(), t = picked[slot % picked.size()];
      const std::uint8_t* px = ep.pixels.data() + (view * static_cast<size_t>(ep.frames) + t) * per;
      put_frame(px, S, out + static_cast<long>(slot) * plane, dx, dy, gain);
    }
    std::copy(ep.text.begin(), ep.text.end(), text + static_cast<long>(i - begin) * spec_.text_dim);
    labels[i - begin] = ep.rewards[static_cast<size_t>(s.frame)];
    if (aux != nullptr) {
      float* a = aux + static_cast<long>(i - begin) * (1 + kAuxValues);
      if (ep.states.empty()) {
        a[0] = -1;  // no target: ignored by the loss
        for (int k = 1; k <= kAuxValues; ++k) a[k] = 0;
      } else {
        const FrameState& st = ep.states[static_cast<size_t>(s.frame)];
        a[0] = static_cast<float>(std::clamp(st.phase, 0, kAuxPhases - 1));
        a[1] = std::min(2.0f, 2.0f * st.ee_object_distance);  // metres, scaled to about [0, 1]
        a[2] = std::clamp(5.0f * st.object_height, -1.0f, 2.0f);
        a[3] = std::min(1.5f, 12.5f * st.gripper_opening);
      }
    }
  }
}

std::string LearnedTrainer::fingerprint() const {
  std::ostringstream os;
  os.precision(10);
  double label_sum = 0;
  for (const Episode& e : episodes_)
    for (float r : e.rewards) label_sum += r;
  os << arch_ << ", " << spec_.describe() << ", aux_weight " << aux_weight_ << ", schedule " << schedule_
     << ", warmup " << warmup_ << ", text_dim "
     << spec_.text_dim << ", batch " << batch_ << ", learning_rate " << learning_rate_ << ", weight_decay "
     << weight_decay_ << ", dropout " << dropout_ << ", shift " << shift_ << ", brightness " << brightness_
     << ", epoch_samples "
     << epoch_samples_ << ", seed " << seed_ << (init_.empty() ? std::string() : ", init " + init_) << "; "
     << episodes_.size() << " episodes, " << train_.size()
     << " training and " << validation_.size() << " validation frames, label sum " << label_sum;
  if (!groups_.empty()) {
    double group_sum = 0;
    for (const Group& g : groups_)
      for (float r : g.labels) group_sum += r;
    os << "; " << train_groups_.size() << " training and " << validation_groups_.size()
       << " validation groups, label sum " << group_sum << ", group_batch " << group_batch_ << ", group_candidates "
       << group_candidates_ << ", rank_weight " << rank_weight_ << ", rank_gap " << rank_gap_ << ", rank_temperature "
       << rank_temperature_;
    // Only when set, so that the trainings of earlier releases keep their fingerprint (and resume).
    if (rank_tie_slope_ > 0) os << ", rank_tie_slope " << rank_tie_slope_;
  }
  return os.str();
}

// One training run's state: the network and its optimiser, the result so far, the best epoch's model.
struct LearnedTrainer::Run {
  Run(const reward_inputs::InputSpec& spec, const std::string& arch, double dropout) : net(spec, arch, dropout) {}
  RewardNet net;
  std::unique_ptr<torch::optim::AdamW> optimizer;
  TrainingResult result;
  std::string fingerprint;
  std::string best_model;  // the best epoch's model so far (a model file's bytes), kept as best.pt
  double best_mae = std::numeric_limits<double>::infinity();
  long steps_per_epoch = 0, total_steps = 0;
};

// The draws of one epoch, each generator seeded by the epoch alone, so that a resumed run draws
// what the killed one would have: the sample order, the augmentation, the groups and their order.
struct LearnedTrainer::Epoch {
  Epoch(std::uint64_t seed, int epoch)
      : rng(seed * 1000003ULL + static_cast<std::uint64_t>(epoch)),
        augment(seed * 1000033ULL + static_cast<std::uint64_t>(epoch) * 7919ULL + 1),
        group_rng(seed * 1000039ULL + static_cast<std::uint64_t>(epoch) * 104729ULL + 3) {}
  std::mt19937_64 rng, augment, group_rng;
  std::vector<Sample> samples;
  std::vector<std::size_t> group_order;
  size_t group_cursor = 0;
};

Result<TrainingResult> LearnedTrainer::train(const TrainingJob& job) try {
  if (train_.empty()) return Status::error("no training frames: every episode given is a validation episode");
  torch::set_num_threads(threads_);
  torch::manual_seed(seed_);
  Run run(spec_, arch_, dropout_);
  begin(run, job);
  const auto start = std::chrono::steady_clock::now();
  long trained = 0;
  double train_seconds = 0;
  for (int epoch = run.result.resumed_at_epoch + 1; epoch <= epochs_; ++epoch) {
    const auto epoch_start = std::chrono::steady_clock::now();
    TrainingProgress pr;
    const long done = train_epoch(run, job, epoch, pr);
    if (run.result.stopped) break;
    const double epoch_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch_start).count();
    train_seconds += epoch_seconds;
    trained += done;
    run.result.epoch_loss.push_back(pr.loss);
    run.result.epoch_val_mae.push_back(validation_mae(run));
    if (!validation_groups_.empty()) run.result.epoch_val_rank.push_back(validation_order(run));
    run.result.epochs_done = epoch;
    end_epoch(run, job, epoch);
    if (job.progress) {
      pr.val_mae = run.result.epoch_val_mae.back();
      pr.val_rank = run.result.epoch_val_rank.empty() ? -1.0 : run.result.epoch_val_rank.back();
      pr.samples_per_second = epoch_seconds > 0 ? static_cast<double>(done) / epoch_seconds : 0.0;
      pr.epoch_done = true;
      job.progress(pr);
    }
  }
  TrainingResult& result = run.result;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.samples_per_second = train_seconds > 0 ? static_cast<double>(trained) / train_seconds : 0.0;
  if (result.epochs_done == 0) result.epochs_done = result.resumed_at_epoch;
  if (!result.stopped) {
    if (run.best_model.empty()) run.best_model = model_bytes(run.net);  // resumed after the last epoch
    write_file(job.model_path, run.best_model);
  }
  return result;
} catch (const c10::Error& e) {
  return Status::error(e.what_without_backtrace());
} catch (const std::exception& e) {
  return Status::error(e.what());
}

// The network and optimiser to start from: seeded weights, a start model's (`init`), or the last
// checkpoint's when resuming. Throws std::runtime_error with the user's message.
void LearnedTrainer::begin(Run& run, const TrainingJob& job) const {
  auto make_optimizer = [&](RewardNet& n) {
    return std::make_unique<torch::optim::AdamW>(
        n->parameters(), torch::optim::AdamWOptions(learning_rate_).weight_decay(weight_decay_));
  };
  if (!init_.empty() && !job.resume) {  // a resumed run's weights come from its checkpoint
    RewardNet start = load_model(init_);
    const std::string have = describe_inputs(start->arch, start->spec), want = describe_inputs(arch_, spec_);
    if (have != want) throw std::runtime_error("init: '" + init_ + "' is a model of " + have + "; this training is " + want);
    run.net = start;
    run.net->drop->options.p(dropout_);
  }
  run.optimizer = make_optimizer(run.net);
  TrainingResult& result = run.result;
  result.train_samples = epoch_samples_ > 0 ? epoch_samples_ : static_cast<long>(train_.size());
  result.validation_samples = static_cast<long>(validation_.size());
  run.fingerprint = fingerprint();
  run.steps_per_epoch = (result.train_samples + batch_ - 1) / batch_;
  run.total_steps = run.steps_per_epoch * epochs_;

  std::error_code ec;
  if (!job.checkpoint_dir.empty()) {
    fs::create_directories(job.checkpoint_dir, ec);
    if (ec) throw std::runtime_error("cannot create checkpoint directory '" + job.checkpoint_dir + "': " + ec.message());
  }
  const auto found = checkpoints(job.checkpoint_dir);
  if (job.resume && found.empty())
    throw std::runtime_error("nothing to resume: no checkpoint (epoch_N.pt) in '" + job.checkpoint_dir + "'");
  if (!job.resume && !found.empty())
    throw std::runtime_error("'" + job.checkpoint_dir + "' holds checkpoints of another run (up to " +
                             found.rbegin()->second.filename().string() +
                             "); resume it, or give another checkpoint directory");
  if (job.resume) {
    const fs::path& last = found.rbegin()->second;
    torch::serialize::InputArchive archive;
    try {
      archive.load_from(last.string());
    } catch (const c10::Error& e) {
      throw std::runtime_error(last.string() + ": cannot read the checkpoint: " + e.what_without_backtrace());
    }
    const auto meta = read_strings(
        archive, {"train.epoch", "train.fingerprint", "train.loss", "train.val_mae", "train.best_epoch", "train.val_rank"});
    if (meta.size() < 5) throw std::runtime_error(last.string() + ": not a checkpoint of the learned trainer");
    if (meta.at("train.fingerprint") != run.fingerprint)
      throw std::runtime_error(last.string() + " was made by another run:\n  it: " + meta.at("train.fingerprint") +
                               "\n  this run: " + run.fingerprint);
    run.net = read_model(archive, last.string());
    run.net->drop->options.p(dropout_);
    run.optimizer = make_optimizer(run.net);
    torch::serialize::InputArchive optimizer_archive;
    archive.read("optimizer", optimizer_archive);
    run.optimizer->load(optimizer_archive);
    result.resumed_at_epoch = std::stoi(meta.at("train.epoch"));
    result.epoch_loss = split_doubles(meta.at("train.loss"));
    result.epoch_val_mae = split_doubles(meta.at("train.val_mae"));
    if (meta.count("train.val_rank")) result.epoch_val_rank = split_doubles(meta.at("train.val_rank"));
    result.best_epoch = std::stoi(meta.at("train.best_epoch"));
    if (result.best_epoch > 0) {
      const fs::path best = fs::path(job.checkpoint_dir) / "best.pt";
      std::ifstream in(best, std::ios::binary);
      run.best_model.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      if (run.best_model.empty())
        throw std::runtime_error(best.string() + ": missing or unreadable; the run cannot be resumed without it");
      run.best_mae = result.epoch_val_mae[static_cast<size_t>(result.best_epoch - 1)];
    }
  }
  run.net->train();
}

// One epoch of optimiser steps: every training frame in a seeded order (or a seeded draw of
// epoch_samples), batch by batch. Returns the samples trained on, `pr` holding the mean loss; sets
// result.stopped when the job's stop flag ended it.
long LearnedTrainer::train_epoch(Run& run, const TrainingJob& job, int epoch, TrainingProgress& pr) const {
  Epoch ep(seed_, epoch);
  torch::manual_seed(seed_ * 1000037ULL + static_cast<std::uint64_t>(epoch));  // this epoch's dropout masks
  std::vector<std::size_t> order(train_.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  shuffle(order, ep.rng);
  // This epoch's groups in a seeded order, taken group_batch at a time, cycling.
  ep.group_order.resize(train_groups_.size());
  for (size_t i = 0; i < ep.group_order.size(); ++i) ep.group_order[i] = i;
  shuffle(ep.group_order, ep.group_rng);
  const long n = run.result.train_samples;
  ep.samples.reserve(static_cast<size_t>(n));
  for (long i = 0; i < n; ++i)
    ep.samples.push_back(train_[i < static_cast<long>(order.size()) ? order[static_cast<size_t>(i)]
                                                                    : static_cast<size_t>(ep.rng() % train_.size())]);
  pr.epoch = epoch;
  pr.epochs = epochs_;
  pr.samples_per_epoch = n;
  pr.val_mae = run.result.epoch_val_mae.empty() ? -1.0 : run.result.epoch_val_mae.back();
  pr.val_rank = run.result.epoch_val_rank.empty() ? -1.0 : run.result.epoch_val_rank.back();
  const auto epoch_start = std::chrono::steady_clock::now();
  double loss_sum = 0;
  long done = 0;
  int batches = 0;
  for (size_t b = 0; b < ep.samples.size(); b += static_cast<size_t>(batch_)) {
    if (job.stop != nullptr && job.stop->load()) {
      run.result.stopped = true;
      break;
    }
    const size_t e = std::min(ep.samples.size(), b + static_cast<size_t>(batch_));
    const long B = static_cast<long>(e - b);
    const double rate = rate_at((epoch - 1) * run.steps_per_epoch + batches, run.total_steps);
    loss_sum += train_batch(run, ep, b, e, rate) * static_cast<double>(B);
    done += B;
    if (++batches % 16 == 0 && job.progress) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch_start).count();
      pr.samples = done;
      pr.loss = loss_sum / static_cast<double>(done);
      pr.samples_per_second = s > 0 ? static_cast<double>(done) / s : 0.0;
      job.progress(pr);
    }
  }
  pr.samples = done;
  pr.loss = loss_sum / static_cast<double>(std::max(1L, done));
  return done;
}

// One optimiser step on samples [b, e) of the epoch at learning rate `rate` (with groups: group_batch
// of them, group_candidates candidates each, in the same forward pass: batch normalisation sees one
// batch); returns the step's loss.
double LearnedTrainer::train_batch(Run& run, Epoch& ep, size_t b, size_t e, double rate) const {
  const int C = spec_.channels(), S = spec_.size, D = spec_.text_dim;
  const bool with_aux = arch_ == "v2" && aux_weight_ > 0;
  const bool with_groups = group_batch_ > 0 && !train_groups_.empty();
  const long B = static_cast<long>(e - b);
  torch::Tensor frames = torch::empty({B, C, S, S});
  torch::Tensor text = torch::empty({B, D});
  torch::Tensor labels = torch::empty({B, 1});
  torch::Tensor aux = torch::empty({B, 1 + kAuxValues});
  fill(ep.samples, b, e, frames.data_ptr<float>(), text.data_ptr<float>(), labels.data_ptr<float>(),
       aux.data_ptr<float>(), shift_ > 0 || brightness_ > 0 ? &ep.augment : nullptr);
  for (auto& group : run.optimizer->param_groups())
    static_cast<torch::optim::AdamWOptions&>(group.options()).lr(rate);
  std::vector<long> group_sizes;
  torch::Tensor gframes, gtext, glabels, gkeys;
  if (with_groups) {
    std::vector<const Group*> chosen;
    std::vector<std::vector<int>> picks;
    std::vector<std::array<int, 2>> shifts;
    std::vector<float> gains;  // one view of each group: all its candidates seen by one camera
    long total = 0;
    for (int k = 0; k < group_batch_; ++k) {
      const Group& g =
          groups_[static_cast<size_t>(train_groups_[ep.group_order[ep.group_cursor++ % ep.group_order.size()]])];
      std::vector<std::size_t> order(g.labels.size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = i;
      shuffle(order, ep.group_rng);
      std::vector<int> pick;
      for (size_t i = 0; i < std::min(order.size(), static_cast<size_t>(group_candidates_)); ++i)
        pick.push_back(static_cast<int>(order[i]));
      const auto span = static_cast<std::uint64_t>(2 * shift_ + 1);
      const int dx = static_cast<int>(ep.group_rng() % span) - shift_;
      const int dy = static_cast<int>(ep.group_rng() % span) - shift_;
      gains.push_back(
          static_cast<float>(1.0 + brightness_ * (2.0 * static_cast<double>(ep.group_rng() >> 11) * 0x1.0p-53 - 1.0)));
      shifts.push_back({dx, dy});
      total += static_cast<long>(pick.size());
      group_sizes.push_back(static_cast<long>(pick.size()));
      chosen.push_back(&g);
      picks.push_back(std::move(pick));
    }
    gframes = torch::empty({total, C, S, S});
    gtext = torch::empty({total, D});
    glabels = torch::empty({total, 1});
    gkeys = torch::empty({total, 1});
    long at = 0;
    for (size_t k = 0; k < chosen.size(); ++k) {
      fill_group(*chosen[k], picks[k], gframes.data_ptr<float>() + at * C * S * S, gtext.data_ptr<float>() + at * D,
                 glabels.data_ptr<float>() + at, gkeys.data_ptr<float>() + at, shifts[k][0], shifts[k][1], gains[k]);
      at += group_sizes[k];
    }
  }
  run.optimizer->zero_grad();
  const auto [all_predicted, all_aux] =
      with_groups ? run.net->forward_all(torch::cat({frames, gframes}), torch::cat({text, gtext}))
                  : run.net->forward_all(frames, text);
  const torch::Tensor predicted = all_predicted.slice(0, 0, B);
  torch::Tensor loss = torch::mse_loss(predicted, labels);
  if (with_aux) {
    const torch::Tensor aux_out = all_aux.slice(0, 0, B);
    const torch::Tensor phase = aux.select(1, 0).to(torch::kLong);
    const torch::Tensor known = phase.ge(0);
    if (known.any().item<bool>()) {
      const torch::Tensor phase_loss = torch::nn::functional::cross_entropy(
          aux_out.slice(1, 0, kAuxPhases).index({known}), phase.index({known}));
      const torch::Tensor value_loss = torch::mse_loss(aux_out.slice(1, kAuxPhases, kAuxPhases + kAuxValues).index({known}),
                                                       aux.slice(1, 1, 1 + kAuxValues).index({known}));
      loss = loss + aux_weight_ * (phase_loss + value_loss);
    }
  }
  if (with_groups) {  // the squared error on the candidates' labels, and their order (by their rank keys)
    const torch::Tensor gpred = all_predicted.slice(0, B);
    torch::Tensor rank = torch::zeros({});
    long at = 0;
    for (long K : group_sizes) {
      rank = rank + pairwise_rank_loss(gpred.slice(0, at, at + K).view({1, K}), gkeys.slice(0, at, at + K).view({1, K}),
                                       rank_gap_, rank_temperature_);
      at += K;
    }
    loss = loss + torch::mse_loss(gpred, glabels) + rank_weight_ * rank / static_cast<double>(group_sizes.size());
  }
  loss.backward();
  run.optimizer->step();
  return loss.item<double>();
}

// The mean absolute error on the validation frames (-1 without any).
double LearnedTrainer::validation_mae(Run& run) const {
  if (validation_.empty()) return -1.0;
  const int C = spec_.channels(), S = spec_.size, D = spec_.text_dim;
  double abs_sum = 0;
  torch::NoGradGuard no_grad;
  run.net->eval();
  constexpr size_t kChunk = 256;
  for (size_t b = 0; b < validation_.size(); b += kChunk) {
    const size_t e = std::min(validation_.size(), b + kChunk);
    const long B = static_cast<long>(e - b);
    torch::Tensor frames = torch::empty({B, C, S, S});
    torch::Tensor text = torch::empty({B, D});
    torch::Tensor labels = torch::empty({B, 1});
    fill(validation_, b, e, frames.data_ptr<float>(), text.data_ptr<float>(), labels.data_ptr<float>(), nullptr,
         nullptr);
    abs_sum += (run.net->forward(frames, text) - labels).abs().sum().item<double>();
  }
  run.net->train();
  return abs_sum / static_cast<double>(validation_.size());
}

// The share of the validation groups' candidate pairs the network puts in their labels' order.
double LearnedTrainer::validation_order(Run& run) const {
  if (validation_groups_.empty()) return -1.0;
  torch::NoGradGuard no_grad;
  run.net->eval();
  double agree = 0;
  long pairs = 0;
  for (int index : validation_groups_) {
    const Group& g = groups_[static_cast<size_t>(index)];
    const long K = static_cast<long>(g.labels.size());
    std::vector<int> all(static_cast<size_t>(K));
    for (int c = 0; c < K; ++c) all[static_cast<size_t>(c)] = c;
    torch::Tensor frames = torch::empty({K, spec_.channels(), spec_.size, spec_.size});
    torch::Tensor text = torch::empty({K, spec_.text_dim});
    torch::Tensor labels = torch::empty({K});
    fill_group(g, all, frames.data_ptr<float>(), text.data_ptr<float>(), labels.data_ptr<float>(), nullptr, 0, 0, 1.0f);
    const OrderAgreement a = order_agreement(run.net->forward(frames, text).view({1, K}), labels.view({1, K}), rank_gap_);
    agree += a.agree;
    pairs += a.pairs;
  }
  run.net->train();
  return pairs > 0 ? agree / static_cast<double>(pairs) : -1.0;
}

// After an epoch: its model kept when its validation MAE is the best so far (best.pt), and a
// checkpoint written (the newest two are kept).
void LearnedTrainer::end_epoch(Run& run, const TrainingJob& job, int epoch) const {
  TrainingResult& result = run.result;
  const bool best = validation_.empty() || result.epoch_val_mae.back() < run.best_mae;
  if (best) {
    run.best_mae = result.epoch_val_mae.back();
    result.best_epoch = epoch;
    run.best_model = model_bytes(run.net);
    if (!job.checkpoint_dir.empty()) write_file((fs::path(job.checkpoint_dir) / "best.pt").string(), run.best_model);
  }
  if (job.checkpoint_dir.empty()) return;
  torch::serialize::OutputArchive archive;
  write_model(archive, run.net,
              {{"train.epoch", std::to_string(epoch)},
               {"train.fingerprint", run.fingerprint},
               {"train.loss", join(result.epoch_loss)},
               {"train.val_mae", join(result.epoch_val_mae)},
               {"train.best_epoch", std::to_string(result.best_epoch)},
               {"train.val_rank", join(result.epoch_val_rank)}});
  torch::serialize::OutputArchive optimizer_archive;
  run.optimizer->save(optimizer_archive);
  archive.write("optimizer", optimizer_archive);
  char name[32];
  std::snprintf(name, sizeof(name), "epoch_%04d.pt", epoch);
  const fs::path path = fs::path(job.checkpoint_dir) / name;
  std::ostringstream bytes;
  archive.save_to(bytes);
  write_file(path.string(), bytes.str());
  // Two checkpoints are kept: the newest, and the one before in case the newest is damaged.
  std::error_code ec;
  for (const auto& [k, old] : checkpoints(job.checkpoint_dir))
    if (k < epoch - 1) fs::remove(old, ec);
}

Status LearnedTrainer::export_model(const std::string& model_path, const std::string& format,
                                    const std::string& out_path) try {
  if (format != "onnx") return Status::error("the learned trainer exports to 'onnx' only, not '" + format + "'");
  RewardNet net = load_model(model_path);
  export_onnx(net, out_path);
  return Status::ok();
} catch (const std::exception& e) {
  return Status::error(e.what());
}

}  // namespace densereward::learned
