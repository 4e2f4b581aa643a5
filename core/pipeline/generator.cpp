#include "core/pipeline/generator.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/config/param_values.h"
#include "core/dataset/hdf5_writer.h"
#include "core/dataset/previews.h"
#include "core/scene/world_factory.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

Params defaults_of(const FactoryInfo& f) {
  Params p;
  for (const ParamSpec& s : f.params) {
    ParamValue v;
    std::string why;
    if (!default_param_value(s, v, why))
      throw ConfigError("plugin '" + f.name + "' declares an unusable default for '" + s.name + "': " + why);
    p.set(s.name, v);
  }
  return p;
}

void write_text(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw RunError("cannot write '" + path.string() + "' (is the disk full?)");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);  // readers never see a half-written file
  if (ec) throw RunError("cannot write '" + path.string() + "': " + ec.message());
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Writes accepted episodes (HDF5 shard, previews) on its own thread, in order, so that encoding
// overlaps the next episode's simulation. At most `depth` episodes wait; a write error is kept and
// rethrown to the generating thread.
class EpisodeWriter {
 public:
  EpisodeWriter(std::string out_dir, int per_shard, bool previews, double fps, std::string env_args, std::string digest)
      : out_(std::move(out_dir)), per_shard_(per_shard), previews_(previews), fps_(fps),
        env_args_(std::move(env_args)), digest_(std::move(digest)), thread_([this] { loop(); }) {}
  ~EpisodeWriter() {
    try {
      finish();
    } catch (...) {  // the error was reported by finish() when it mattered
    }
  }

  void push(int index, EpisodeResult&& episode) {
    std::unique_lock<std::mutex> lock(mutex_);
    rethrow_locked();
    room_.wait(lock, [this] { return queue_.size() < kDepth || error_; });
    rethrow_locked();
    queue_.emplace_back(index, std::move(episode));
    ready_.notify_one();
  }
  // Waits for every queued episode to be written; rethrows a write error.
  void finish() {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      done_ = true;
      ready_.notify_one();
    }
    if (thread_.joinable()) thread_.join();
    std::lock_guard<std::mutex> lock(mutex_);
    rethrow_locked();
  }
  double seconds() const { return seconds_; }

 private:
  static constexpr size_t kDepth = 2;
  void rethrow_locked() {
    if (error_) {
      auto e = error_;
      error_ = nullptr;
      std::rethrow_exception(e);
    }
  }
  void loop() {
    for (;;) {
      std::pair<int, EpisodeResult> item;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        ready_.wait(lock, [this] { return !queue_.empty() || done_; });
        if (queue_.empty()) break;
        item = std::move(queue_.front());
        queue_.pop_front();
        room_.notify_one();
      }
      const auto t0 = std::chrono::steady_clock::now();
      try {
        write(item.first, item.second);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = std::current_exception();
        queue_.clear();
        room_.notify_all();
        break;
      }
      seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    shard_.reset();
  }
  void write(int index, const EpisodeResult& ep) {
    if (!shard_ || shard_->episodes() >= per_shard_) {
      shard_.reset();
      char name[32];
      std::snprintf(name, sizeof(name), "data_%03d.hdf5", shard_index_++);
      shard_ = std::make_unique<Hdf5ShardWriter>((fs::path(out_) / name).string(), env_args_);
    }
    shard_->write(index, ep, digest_);
    if (previews_) {
      const std::string base = (fs::path(out_) / "previews" / ("demo_" + std::to_string(index))).string();
      write_reward_plot(base + "_reward.png", ep);
      write_preview_video(base + ".mp4", ep, fps_);
    }
  }

  std::string out_;
  int per_shard_;
  bool previews_;
  double fps_;
  std::string env_args_, digest_;
  std::unique_ptr<Hdf5ShardWriter> shard_;
  int shard_index_ = 0;
  double seconds_ = 0;
  std::mutex mutex_;
  std::condition_variable ready_, room_;
  std::deque<std::pair<int, EpisodeResult>> queue_;
  bool done_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: starts after every member above exists
};

}  // namespace

struct Generator::Impl {
  struct Mode {
    std::string name;
    double weight = 1;
    PluginPtr<FailureMode> mode;
    PluginPtr<RewardCurve> curve;
  };
  const PipelineConfig& config;
  WorldFactory factory;
  EpisodeOptions episode;
  std::string source;
  PluginPtr<PhysicsBackend> physics;
  PluginPtr<Renderer> renderer;
  PluginPtr<GraspSampler> grasp;
  PluginPtr<MotionPlanner> planner;
  std::vector<Mode> modes;

  Impl(const PipelineConfig& cfg, PluginRegistry& registry)
      : config(cfg), factory(cfg), episode(episode_options(cfg.require("episode").extras)) {
    auto make = [&](const std::string& key, auto tag) {
      using I = typename decltype(tag)::type;
      const ConfigBlock& b = cfg.require(key);
      return registry.create<I>(*b.factory, b.params);
    };
    physics = make("physics", std::type_identity<PhysicsBackend>{});
    source = cfg.require("physics").plugin;
    renderer = make("renderer", std::type_identity<Renderer>{});
    grasp = make("grasp", std::type_identity<GraspSampler>{});
    planner = make("planner", std::type_identity<MotionPlanner>{});
    if (cfg.slot_list("modes").empty())
      throw ConfigError(cfg.source() + ": generate needs a 'modes' list, e.g. 'modes: [{ plugin: success }]'");
    double total = 0;
    for (const ConfigBlock& b : cfg.slot_list("modes")) {
      Mode m;
      m.name = b.plugin;
      m.weight = b.extras.get_double("weight");
      total += m.weight;
      m.mode = registry.create<FailureMode>(*b.factory, b.params);
      if (const ConfigBlock* c = b.child("curve")) {
        m.curve = registry.create<RewardCurve>(*c->factory, c->params);
      } else {
        const std::string name = m.mode->curve(EpisodeRecord{}).curve;
        const FactoryInfo& f = registry.resolve(RewardCurve::kKind, name, "", "", b.slot + " (default curve)");
        m.curve = registry.create<RewardCurve>(f, defaults_of(f));
      }
      modes.push_back(std::move(m));
    }
    if (total <= 0)
      throw ConfigError(cfg.source() + ": the weights of 'modes' sum to zero; give at least one mode a weight > 0");
  }

  // Accepted episodes wanted per mode: `per_mode` each, or `total` split by weight (largest
  // remainders, ties to the earlier mode).
  std::vector<int> targets(int total, int per_mode) const {
    std::vector<int> out(modes.size(), 0);
    if (per_mode > 0) {
      for (size_t i = 0; i < modes.size(); ++i) out[i] = modes[i].weight > 0 ? per_mode : 0;
      return out;
    }
    double sum = 0;
    for (const Mode& m : modes) sum += m.weight;
    std::vector<std::pair<double, size_t>> remainders;
    int given = 0;
    for (size_t i = 0; i < modes.size(); ++i) {
      const double share = total * modes[i].weight / sum;
      out[i] = static_cast<int>(share);
      given += out[i];
      remainders.push_back({-(share - out[i]), i});
    }
    std::stable_sort(remainders.begin(), remainders.end());
    for (size_t k = 0; given < total; ++k, ++given) ++out[remainders[k % remainders.size()].second];
    return out;
  }
};

Generator::Generator(const PipelineConfig& config, PluginRegistry& registry)
    : impl_(std::make_unique<Impl>(config, registry)) {}
Generator::~Generator() = default;

GenerationStats Generator::run(const GenerateOptions& o, const std::function<void(const Progress&)>& progress) {
  Impl& im = *impl_;
  GenerationStats stats;
  stats.source = im.source;
  std::error_code ec;
  fs::create_directories(fs::path(o.out_dir) / "previews", ec);
  if (ec) throw RunError("cannot create output directory '" + o.out_dir + "': " + ec.message());
  write_text(fs::path(o.out_dir) / "config.yaml", im.config.effective_yaml());
  const std::string digest = im.config.digest();
  const std::string env_args = "{\"config_digest\": \"" + digest + "\", \"source\": \"" + im.source + "\"}";

  const std::vector<int> target = im.targets(o.episodes, o.episodes_per_mode);
  std::vector<bool> stopped(im.modes.size(), false);
  std::vector<std::string> stop_messages;
  const auto t0 = std::chrono::steady_clock::now();
  EpisodeWriter writer(o.out_dir, o.episodes_per_shard, o.previews, im.episode.frame_hz, env_args, digest);
  EpisodeRunner runner(im.factory, im.episode);
  int wanted = 0;
  for (int t : target) wanted += t;
  for (size_t i = 0; i < im.modes.size(); ++i) stats.modes[im.modes[i].name].target = target[i];
  for (int attempt = 0;; ++attempt) {
    // The unfinished mode furthest behind its target.
    size_t mi = im.modes.size();
    double best_key = 1e300;
    for (size_t i = 0; i < im.modes.size(); ++i) {
      const ModeStats& m = stats.modes[im.modes[i].name];
      if (stopped[i] || m.accepted >= target[i]) continue;
      const double key = (m.accepted + 1.0) / target[i];
      if (key < best_key) {
        best_key = key;
        mi = i;
      }
    }
    if (mi == im.modes.size()) break;
    Impl::Mode& mode = im.modes[mi];
    ModeStats& ms = stats.modes[mode.name];
    const int bound = o.max_attempts > 0 ? o.max_attempts : 5 * target[mi] + 20;
    if (ms.attempts >= bound) {
      // This mode cannot reach its target within the bound: stop it, let the others go on.
      std::string top;
      int count = 0;
      for (const auto& [reason, n] : ms.rejections)
        if (n > count) {
          count = n;
          top = reason;
        }
      stopped[mi] = true;
      ms.stopped = "stopped after " + std::to_string(ms.attempts) + " attempts with " + std::to_string(ms.accepted) +
                   " of " + std::to_string(target[mi]) + " accepted; most common rejection: '" + top + "' (" +
                   std::to_string(count) + "x)";
      stop_messages.push_back("mode '" + mode.name + "' " + ms.stopped);
      if (progress) progress({stats.accepted, wanted, stats.attempts, stats.attempts - stats.accepted, stats.wall_seconds,
                              "mode " + mode.name + " " + ms.stopped});
      continue;
    }
    EpisodePlugins plugins{im.physics.get(), im.renderer.get(), im.grasp.get(), im.planner.get(), mode.mode.get(),
                           mode.curve.get()};
    const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(stats.attempts);
    EpisodeResult ep = runner.run(seed, mode.name, plugins);
    ep.record.source = im.source;
    ++ms.attempts;
    ++stats.attempts;
    auto add = [](StageTimes& a, const StageTimes& b) {
      a.scene += b.scene; a.grasp += b.grasp; a.ik += b.ik; a.planning += b.planning;
      a.physics += b.physics; a.rendering += b.rendering; a.labelling += b.labelling; a.plans += b.plans;
      a.plan_seconds.insert(a.plan_seconds.end(), b.plan_seconds.begin(), b.plan_seconds.end());
    };
    add(stats.times, ep.times);
    std::string line;
    if (ep.accepted) {
      const long n = static_cast<long>(ep.record.frames.size());
      line = "seed " + std::to_string(seed) + " " + mode.name + ": accepted, " + std::to_string(n) + " frames, \"" +
             ep.record.instruction + "\"";
      writer.push(stats.accepted, std::move(ep));
      ++ms.accepted;
      ++stats.accepted;
      ms.frames += n;
      stats.frames += n;
    } else {
      ++ms.rejections[ep.reject_reason];
      ++stats.rejections[ep.reject_reason];
      line = "seed " + std::to_string(seed) + " " + mode.name + ": rejected (" + ep.reject_reason + ")";
    }
    stats.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (progress) progress({stats.accepted, wanted, stats.attempts, stats.attempts - stats.accepted, stats.wall_seconds, line});
  }
  writer.finish();
  stats.writing_seconds = writer.seconds();
  stats.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_text(fs::path(o.out_dir) / "stats.json", stats_json(stats));
  write_text(fs::path(o.out_dir) / "stats.md", stats_markdown(stats));
  if (!stop_messages.empty()) {
    std::string text;
    for (const auto& m : stop_messages) text += (text.empty() ? "" : "; ") + m;
    throw RunError("the dataset is incomplete (" + std::to_string(stats.accepted) + " of " + std::to_string(wanted) +
                   " episodes written, every one readable): " + text);
  }
  return stats;
}

std::string stats_json(const GenerationStats& s) {
  std::ostringstream os;
  os.precision(6);
  os << "{\n  \"source\": \"" << s.source << "\",\n  \"episodes\": " << s.accepted << ",\n  \"attempts\": " << s.attempts
     << ",\n  \"frames\": " << s.frames << ",\n  \"acceptance_rate\": " << (s.attempts ? double(s.accepted) / s.attempts : 0.0)
     << ",\n  \"wall_seconds\": " << s.wall_seconds
     << ",\n  \"accepted_per_second\": " << (s.wall_seconds > 0 ? s.accepted / s.wall_seconds : 0.0) << ",\n  \"modes\": {";
  bool first = true;
  for (const auto& [name, m] : s.modes) {
    os << (first ? "" : ",") << "\n    \"" << name << "\": {\"episodes\": " << m.accepted << ", \"attempts\": " << m.attempts
       << ", \"frames\": " << m.frames << ", \"mean_length\": " << (m.accepted ? double(m.frames) / m.accepted : 0.0)
       << ", \"target\": " << m.target << ", \"stopped\": \"" << m.stopped << "\", \"rejections\": {";
    bool f2 = true;
    for (const auto& [r, n] : m.rejections) {
      os << (f2 ? "" : ", ") << "\"" << r << "\": " << n;
      f2 = false;
    }
    os << "}}";
    first = false;
  }
  os << "\n  },\n  \"rejections\": {";
  first = true;
  for (const auto& [r, n] : s.rejections) {
    os << (first ? "" : ", ") << "\"" << r << "\": " << n;
    first = false;
  }
  const StageTimes& t = s.times;
  os << "},\n  \"seconds\": {\"scene\": " << t.scene << ", \"grasp\": " << t.grasp << ", \"ik\": " << t.ik
     << ", \"planning\": " << t.planning << ", \"physics\": " << t.physics << ", \"rendering\": " << t.rendering
     << ", \"labelling\": " << t.labelling << ", \"writing\": " << s.writing_seconds << "},\n  \"plans\": " << t.plans
     << ",\n  \"median_plan_ms\": " << 1000 * median(t.plan_seconds) << "\n}\n";
  return os.str();
}

std::string stats_markdown(const GenerationStats& s) {
  std::ostringstream os;
  os.precision(3);
  os << "# Dataset statistics\n\n| source | mode | episodes | frames | mean length | attempts | acceptance |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const auto& [name, m] : s.modes)
    os << "| " << s.source << " | " << name << " | " << m.accepted << " | " << m.frames << " | "
       << (m.accepted ? double(m.frames) / m.accepted : 0.0) << " | " << m.attempts << " | "
       << (m.attempts ? 100.0 * m.accepted / m.attempts : 0.0) << "% |\n";
  os << "| " << s.source << " | **all** | " << s.accepted << " | " << s.frames << " | "
     << (s.accepted ? double(s.frames) / s.accepted : 0.0) << " | " << s.attempts << " | "
     << (s.attempts ? 100.0 * s.accepted / s.attempts : 0.0) << "% |\n\n";
  os << "## Rejections\n\n| reason | count |\n|---|---|\n";
  for (const auto& [r, n] : s.rejections) os << "| " << r << " | " << n << " |\n";
  if (s.rejections.empty()) os << "| (none) | 0 |\n";
  const StageTimes& t = s.times;
  os << "\n## Time per stage (s, all attempts)\n\n| scene | grasp | IK | planning | physics | rendering | labels | "
        "writing (own thread) | wall |\n|---|---|---|---|---|---|---|---|---|\n| "
     << t.scene << " | " << t.grasp << " | " << t.ik << " | " << t.planning << " | " << t.physics << " | " << t.rendering
     << " | " << t.labelling << " | " << s.writing_seconds << " | " << s.wall_seconds
     << " |\n\nMedian planning time per request: "
     << 1000 * median(t.plan_seconds) << " ms over " << t.plans << " requests.\n";
  return os.str();
}

}  // namespace densereward
