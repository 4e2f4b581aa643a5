#include "core/pipeline/generator.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <functional>
#include <optional>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/common/files.h"
#include "core/common/tab_lines.h"
#include "core/config/param_values.h"
#include "core/dataset/hdf5_shards.h"
#include "core/dataset/hdf5_writer.h"
#include "core/pipeline/run_directory.h"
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

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Episode-slot seeds: slot s tries seed + s * kSeedStride + r, r < kSeedStride.
constexpr std::uint64_t kSeedStride = 1000;

// What a worker hands the writer: a finished slot, with its episode when accepted.
struct Finished {
  SlotRecord record;
  EpisodeResult episode;     // thread isolation
  std::string instruction;
  bool prewritten = false;   // process isolation: the worker wrote pending_file(slot).tmp
};

}  // namespace

struct Generator::Impl {
  struct Mode {
    std::string name;
    double weight = 1;
    PluginPtr<FailureMode> mode;
    PluginPtr<RewardCurve> curve;
  };
  // One worker's plugin instances: nothing is shared between workers.
  struct PluginSet {
    PluginPtr<PhysicsBackend> physics;
    PluginPtr<Renderer> renderer;
    PluginPtr<GraspSampler> grasp;
    PluginPtr<MotionPlanner> planner;
    std::vector<Mode> modes;
    std::vector<PluginLibrary> libraries;  // every plugin's library, for naming one that faults
  };
  const PipelineConfig& config;
  PluginRegistry& registry;
  WorldFactory factory;
  EpisodeOptions episode;
  std::string source;
  std::vector<std::string> mode_names;
  std::vector<double> weights;
  std::unique_ptr<PluginSet> first;  // made by the constructor (it checks the config); worker 0 uses it
  std::mutex create_mutex;

  Impl(const PipelineConfig& cfg, PluginRegistry& reg)
      : config(cfg), registry(reg), factory(cfg), episode(episode_options(cfg.require("episode").extras)) {
    source = cfg.require("physics").plugin;
    if (cfg.slot_list("modes").empty())
      throw ConfigError(cfg.source() + ": generate needs a 'modes' list, e.g. 'modes: [{ plugin: success }]'");
    double total = 0;
    for (const ConfigBlock& b : cfg.slot_list("modes")) {
      mode_names.push_back(b.plugin);
      weights.push_back(b.extras.get_double("weight"));
      total += weights.back();
    }
    if (total <= 0)
      throw ConfigError(cfg.source() + ": the weights of 'modes' sum to zero; give at least one mode a weight > 0");
    first = make_set();
  }

  std::unique_ptr<PluginSet> make_set() {
    std::lock_guard<std::mutex> lock(create_mutex);
    auto set = std::make_unique<PluginSet>();
    auto make = [&](const std::string& key, auto tag) {
      using I = typename decltype(tag)::type;
      const ConfigBlock& b = config.require(key);
      set->libraries.push_back({b.factory->library_path, b.factory->kind, b.factory->name});
      return registry.create<I>(*b.factory, b.params);
    };
    set->physics = make("physics", std::type_identity<PhysicsBackend>{});
    set->renderer = make("renderer", std::type_identity<Renderer>{});
    set->grasp = make("grasp", std::type_identity<GraspSampler>{});
    set->planner = make("planner", std::type_identity<MotionPlanner>{});
    for (const ConfigBlock& b : config.slot_list("modes")) {
      Mode m;
      m.name = b.plugin;
      m.weight = b.extras.get_double("weight");
      set->libraries.push_back({b.factory->library_path, b.factory->kind, b.factory->name});
      m.mode = registry.create<FailureMode>(*b.factory, b.params);
      if (const ConfigBlock* c = b.child("curve")) {
        set->libraries.push_back({c->factory->library_path, c->factory->kind, c->factory->name});
        m.curve = registry.create<RewardCurve>(*c->factory, c->params);
      } else {
        const std::string name = m.mode->curve(EpisodeRecord{}).curve;
        const FactoryInfo& f = registry.resolve(RewardCurve::kKind, name, "", "", b.slot + " (default curve)");
        set->libraries.push_back({f.library_path, f.kind, f.name});
        m.curve = registry.create<RewardCurve>(f, defaults_of(f));
      }
      set->modes.push_back(std::move(m));
    }
    return set;
  }

  // The file attributes every shard of this config carries.
  std::string env_args() const {
    return "{\"config_digest\": \"" + config.digest() + "\", \"source\": \"" + source + "\"}";
  }

  // One attempt of `slot` with mode `mi` in this thread; an accepted episode's previews are
  // written to `previews_dir` unless it is empty.
  EpisodeResult attempt(PluginSet& set, const EpisodeRunner& runner, int slot, int mi, std::uint64_t seed,
                        const std::string& previews_dir);

  // Accepted episodes wanted per mode: `per_mode` each, or `total` split by weight (largest
  // remainders, ties to the earlier mode).
  std::vector<int> targets(int total, int per_mode, const std::vector<std::string>& only) const {
    std::vector<double> weights = this->weights;
    for (const std::string& m : only)
      if (std::find(mode_names.begin(), mode_names.end(), m) == mode_names.end()) {
        std::string names;
        for (const auto& n : mode_names) names += (names.empty() ? "" : ", ") + n;
        throw ConfigError("--modes: '" + m + "' is not a mode of " + config.source() + " (its modes: " + names + ")");
      }
    if (!only.empty())
      for (size_t i = 0; i < weights.size(); ++i)
        if (std::find(only.begin(), only.end(), mode_names[i]) == only.end()) weights[i] = 0;
    std::vector<int> out(weights.size(), 0);
    if (per_mode > 0) {
      for (size_t i = 0; i < weights.size(); ++i) out[i] = weights[i] > 0 ? per_mode : 0;
      return out;
    }
    double sum = 0;
    for (double w : weights) sum += w;
    std::vector<std::pair<double, size_t>> remainders;
    int given = 0;
    for (size_t i = 0; i < weights.size(); ++i) {
      const double share = total * weights[i] / sum;
      out[i] = static_cast<int>(share);
      given += out[i];
      remainders.push_back({-(share - out[i]), i});
    }
    std::stable_sort(remainders.begin(), remainders.end());
    for (size_t k = 0; given < total; ++k, ++given) ++out[remainders[k % remainders.size()].second];
    return out;
  }

  // The mode of every slot: each next slot goes to the mode furthest behind its target, so the
  // modes are interleaved evenly whatever their shares.
  static std::vector<int> slot_modes(const std::vector<int>& target) {
    std::vector<int> out, given(target.size(), 0);
    int total = 0;
    for (int t : target) total += t;
    for (int s = 0; s < total; ++s) {
      size_t best = target.size();
      double key = 1e300;
      for (size_t i = 0; i < target.size(); ++i) {
        if (given[i] >= target[i]) continue;
        const double k = (given[i] + 1.0) / target[i];
        if (k < key) {
          key = k;
          best = i;
        }
      }
      ++given[best];
      out.push_back(static_cast<int>(best));
    }
    return out;
  }
};

Generator::Generator(const PipelineConfig& config, PluginRegistry& registry)
    : impl_(std::make_unique<Impl>(config, registry)) {}
Generator::~Generator() = default;

namespace {

void add_times(StageTimes& a, const StageTimes& b) {
  a.scene += b.scene; a.grasp += b.grasp; a.ik += b.ik; a.planning += b.planning;
  a.physics += b.physics; a.rendering += b.rendering; a.labelling += b.labelling; a.plans += b.plans;
  a.plan_seconds.insert(a.plan_seconds.end(), b.plan_seconds.begin(), b.plan_seconds.end());
  a.steps += b.steps;
  a.renders += b.renders;
}

// Previews are written under temporary names and renamed, like every other output.
void write_previews(const fs::path& dir, int slot, const EpisodeResult& ep, double fps) {
  const fs::path base = dir / ("demo_" + std::to_string(slot));
  write_reward_plot(base.string() + ".part.png", ep);
  write_preview_video(base.string() + ".part.mp4", ep, fps);
  std::error_code ec;
  fs::rename(base.string() + ".part.png", base.string() + "_reward.png", ec);
  if (!ec && fs::exists(base.string() + ".part.mp4")) fs::rename(base.string() + ".part.mp4", base.string() + ".mp4", ec);
  if (ec) throw RunError("cannot write the previews of demo_" + std::to_string(slot) + " in '" + dir.string() + "': " + ec.message());
}

// One attempt as a worker hands it to the slot loop.
struct Attempt {
  EpisodeResult episode;     // thread isolation: the episode itself
  SlotRecord record;         // this attempt alone: accepted, frames, rejections, times
  std::string instruction;
  bool prewritten = false;   // process isolation: the worker wrote the pending file's .tmp itself
  std::optional<WorkerFault> fault;  // the worker process died, timed out or ran out of memory
};

// The record of one attempt, which the slot loop adds up into its slot's.
SlotRecord attempt_record(int slot, const std::string& mode, std::uint64_t seed, const EpisodeResult& ep) {
  SlotRecord r;
  r.slot = slot;
  r.mode = mode;
  r.accepted = ep.accepted;
  r.seed = seed;
  r.attempts = 1;
  r.times = ep.times;
  if (ep.accepted) r.frames = static_cast<long>(ep.record.frames.size());
  else r.rejections[ep.reject_reason] = 1;
  return r;
}

// An answer to the supervisor; throws when it is gone.
void answer(int fd, const std::string& line) {
  if (!write_all(fd, line + "\n")) throw RunError(std::string("worker: cannot write to the supervisor: ") + std::strerror(errno));
}

// The supervisor's end of one worker process: started on first use and again after a fault.
class ProcessAttempts {
 public:
  ProcessAttempts(std::vector<std::string> argv, WorkerLimits limits, std::string digest, std::atomic<int>& restarts)
      : argv_(std::move(argv)), limits_(limits), digest_(std::move(digest)), restarts_(restarts) {}

  Attempt run(int slot, int mi, std::uint64_t seed, const std::string& file, const std::string& previews_dir) {
    if (!process_) start();
    Attempt a;
    process_->send("attempt\t" + std::to_string(slot) + "\t" + std::to_string(mi) + "\t" + std::to_string(seed) + "\t" +
                   file + "\t" + (previews_dir.empty() ? "-" : previews_dir));
    WorkerFault fault;
    const std::optional<std::string> line = process_->receive(fault);
    if (!line) {
      process_.reset();
      a.fault = fault;
      a.record.seed = seed;
      return a;
    }
    const std::vector<std::string> f = split_tabs(*line);
    if (f.size() >= 2 && f[0] == "error") throw RunError(f[1]);
    if (f.size() < 2 || f[0] != "result") throw RunError("worker process: unexpected answer '" + one_field(*line) + "'");
    a.record = slot_from_json(f[1]);
    a.instruction = f.size() > 2 ? f[2] : "";
    a.prewritten = a.record.accepted;
    return a;
  }

 private:
  void start() {
    if (started_) restarts_.fetch_add(1);
    started_ = true;
    process_ = std::make_unique<WorkerProcess>(argv_, limits_);
    WorkerFault fault;
    const std::optional<std::string> line = process_->receive(fault);
    std::string command;
    for (const std::string& a : argv_) command += (command.empty() ? "" : " ") + a;
    if (!line) throw RunError("a worker process died while starting (" + fault.text(limits_) + "); command: " + command);
    const std::vector<std::string> f = split_tabs(*line);
    if (f.size() >= 2 && f[0] == "error") throw RunError(f[1]);
    if (f.size() < 2 || f[0] != "ready") throw RunError("a worker process answered '" + one_field(*line) + "' when starting; command: " + command);
    if (f[1] != digest_)
      throw RunError("a worker process loaded a different configuration (digest " + f[1] + ", expected " + digest_ +
                     "); command: " + command);
  }

  std::vector<std::string> argv_;
  WorkerLimits limits_;
  std::string digest_;
  std::atomic<int>& restarts_;
  std::unique_ptr<WorkerProcess> process_;
  bool started_ = false;
};

}  // namespace

EpisodeResult Generator::Impl::attempt(PluginSet& set, const EpisodeRunner& runner, int slot, int mi,
                                       std::uint64_t seed, const std::string& previews_dir) {
  Mode& mode = set.modes[static_cast<size_t>(mi)];
  EpisodePlugins plugins{set.physics.get(), set.renderer.get(), set.grasp.get(), set.planner.get(),
                         mode.mode.get(), mode.curve.get()};
  EpisodeResult ep = runner.run(seed, mode.name, plugins);
  ep.record.source = source;
  if (ep.accepted && !previews_dir.empty()) write_previews(previews_dir, slot, ep, episode.frame_hz);
  return ep;
}

int Generator::serve(int in_fd, int out_fd) {
  Impl& im = *impl_;
  if (!im.first) im.first = im.make_set();
  install_fault_reporter(out_fd, im.first->libraries);
  FILE* in = ::fdopen(in_fd, "r");
  if (!in) throw RunError(std::string("worker: cannot read the supervisor's pipe: ") + std::strerror(errno));
  const std::string digest = im.config.digest(), env_args = im.env_args();
  answer(out_fd, "ready\t" + digest);
  EpisodeRunner runner(im.factory, im.episode);
  char* buf = nullptr;
  size_t cap = 0;
  int code = 0;
  for (ssize_t n; (n = ::getline(&buf, &cap, in)) > 0;) {
    std::string line(buf, static_cast<size_t>(n));
    if (!line.empty() && line.back() == '\n') line.pop_back();
    const std::vector<std::string> f = split_tabs(line);
    try {
      if (f.size() != 6 || f[0] != "attempt") throw RunError("worker: unexpected request '" + one_field(line) + "'");
      const int slot = std::stoi(f[1]), mi = std::stoi(f[2]);
      const std::uint64_t seed = std::stoull(f[3]);
      if (mi < 0 || mi >= static_cast<int>(im.first->modes.size())) throw RunError("worker: no mode " + f[2]);
      EpisodeResult ep = im.attempt(*im.first, runner, slot, mi, seed, f[5] == "-" ? "" : f[5]);
      const SlotRecord r = attempt_record(slot, im.mode_names[static_cast<size_t>(mi)], seed, ep);
      if (ep.accepted) {
        {
          Hdf5ShardWriter w(f[4], env_args);
          w.write(slot, ep, digest);
        }
        sync_file(f[4]);
      }
      answer(out_fd, "result\t" + slot_json(r) + "\t" + one_field(ep.record.instruction));
    } catch (const std::bad_alloc&) {
      report_fault("memory");
      code = 3;
      break;
    } catch (const std::exception& e) {
      answer(out_fd, "error\t" + one_field(e.what()));
      code = 1;
      break;
    }
  }
  std::free(buf);
  std::fclose(in);
  return code;
}

void add_slot(GenerationStats& stats, const SlotRecord& r) {
  ModeStats& ms = stats.modes[r.mode];
  ms.attempts += r.attempts;
  stats.attempts += r.attempts;
  for (const auto& [reason, n] : r.rejections) {
    ms.rejections[reason] += n;
    stats.rejections[reason] += n;
  }
  add_times(stats.times, r.times);
  const StageTimes& t = r.times;
  ms.seconds += t.scene + t.grasp + t.ik + t.planning + t.physics + t.rendering + t.labelling;
  ms.physics_seconds += t.physics;
  if (r.accepted) {
    ++ms.accepted;
    ++stats.accepted;
    ms.frames += r.frames;
    stats.frames += r.frames;
    return;
  }
  if (!r.stopped.empty()) {
    ms.stopped = r.stopped;
    return;
  }
  std::string top;
  int count = 0;
  for (const auto& [reason, n] : r.rejections)
    if (n > count) {
      count = n;
      top = reason;
    }
  ms.stopped = "stopped: episode slot " + std::to_string(r.slot) + " was rejected " + std::to_string(r.attempts) +
               " times; most common rejection: '" + top + "' (" + std::to_string(count) + "x)";
}

GenerationStats Generator::run(const GenerateOptions& o, const std::function<void(const Progress&)>& progress) {
  Impl& im = *impl_;
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
    throw ConfigError("--shard " + std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count) +
                      ": K must be in 0.." + std::to_string(o.shard_count - 1) + " for N = " + std::to_string(o.shard_count));
  if (o.max_attempts < 1 || static_cast<std::uint64_t>(o.max_attempts) > kSeedStride)
    throw ConfigError("--max-attempts must be in 1.." + std::to_string(kSeedStride));
  if (o.workers < 1) throw ConfigError("--workers must be at least 1");
  const std::string isolation =
      !o.isolation.empty() ? o.isolation : o.workers > 1 && !o.worker_command.empty() ? "process" : "thread";
  if (isolation != "thread" && isolation != "process")
    throw ConfigError("--isolation: '" + isolation + "' is neither 'thread' nor 'process'");
  if (isolation == "process" && o.worker_command.empty())
    throw ConfigError("--isolation process: no command to start worker processes with (the densereward CLI sets it)");
  if (o.max_crashes < 1) throw ConfigError("--max-crashes must be at least 1");
  const bool process = isolation == "process";

  // The slots: the whole run's, then this shard's.
  const std::vector<int> target_all = im.targets(o.episodes, o.episodes_per_mode, o.modes);
  const std::vector<int> mode_of = Impl::slot_modes(target_all);
  std::vector<int> slots;  // this shard's, in order; position in it = position in the shard files
  for (int s = 0; s < static_cast<int>(mode_of.size()); ++s)
    if (s % o.shard_count == o.shard_index) slots.push_back(s);

  RunSettings settings;
  settings.config_digest = im.config.digest();
  settings.source = im.source;
  settings.episodes = o.episodes_per_mode > 0 ? 0 : o.episodes;
  settings.episodes_per_mode = o.episodes_per_mode;
  settings.seed = o.seed;
  settings.episodes_per_shard = o.episodes_per_shard;
  settings.previews = o.previews;
  settings.max_attempts = o.max_attempts;
  settings.shard_index = o.shard_index;
  settings.shard_count = o.shard_count;
  settings.slots = static_cast<int>(mode_of.size());
  for (const std::string& m : o.modes) settings.modes += (settings.modes.empty() ? "" : ",") + m;

  RunDirectory dir(o.out_dir);
  const fs::path out(o.out_dir);
  std::vector<SlotRecord> journal;
  if (o.resume) {
    const RunSettings before = dir.read_settings();
    std::vector<std::string> diff = settings_differences(before, settings);
    if (before.config_digest != settings.config_digest) {
      std::ifstream in(out / "config.yaml");
      std::stringstream old_yaml;
      old_yaml << in.rdbuf();
      for (const auto& d : config_differences(old_yaml.str(), im.config.effective_yaml())) diff.push_back(d);
      if (diff.empty()) diff.push_back("config digest " + before.config_digest + " -> " + settings.config_digest);
    }
    if (!diff.empty()) {
      std::string text;
      for (const auto& d : diff) text += "\n  " + d;
      throw ConfigError("cannot resume '" + o.out_dir + "': it was made with other settings (run -> now):" + text);
    }
    dir.remove_temporaries();
    journal = dir.read_journal();
  } else if (dir.holds_run()) {
    if (!o.overwrite)
      throw ConfigError("'" + o.out_dir + "' already holds a run or dataset; continue it with --resume, replace it "
                        "with --overwrite, or choose another --out");
    dir.clear();
  }
  std::error_code ec;
  fs::create_directories(out / "previews", ec);
  fs::create_directories(out / "pending", ec);
  if (ec) throw RunError("cannot create output directory '" + o.out_dir + "': " + ec.message());
  write_file_atomic((out / "config.yaml").string(), im.config.effective_yaml());
  settings.status = "running";
  dir.write_settings(settings);
  const std::string digest = settings.config_digest;
  const std::string env_args = im.env_args();

  // What is already done: journal lines whose episode is in a pending file or a shard.
  const int per_shard = o.episodes_per_shard;
  std::map<int, int> position;  // slot -> position in this shard's list
  for (size_t k = 0; k < slots.size(); ++k) position[slots[k]] = static_cast<int>(k);
  const int shard_files = static_cast<int>((slots.size() + static_cast<size_t>(per_shard) - 1) / static_cast<size_t>(per_shard));
  std::vector<bool> shard_written(static_cast<size_t>(shard_files), false);
  for (int f = 0; f < shard_files; ++f) shard_written[static_cast<size_t>(f)] = fs::is_regular_file(dir.shard_file(f));
  std::map<int, SlotRecord> done;  // slot -> record
  for (SlotRecord& r : journal) {
    const auto it = position.find(r.slot);
    if (it == position.end()) continue;
    const bool stored = !r.accepted || fs::exists(dir.pending_file(r.slot)) ||
                        shard_written[static_cast<size_t>(it->second / per_shard)];
    if (stored) done[r.slot] = std::move(r);
  }

  GenerationStats stats;
  stats.source = im.source;
  stats.isolation = isolation;
  if (process) im.first.reset();  // the workers' plugins live in their processes
  stats.resumed_slots = static_cast<int>(done.size());
  std::vector<bool> stopped(im.mode_names.size(), false);
  for (const int s : slots) ++stats.modes[im.mode_names[static_cast<size_t>(mode_of[static_cast<size_t>(s)])]].target;
  auto account = [&](const SlotRecord& r) {
    add_slot(stats, r);
    if (!r.accepted) {
      const auto it = std::find(im.mode_names.begin(), im.mode_names.end(), r.mode);
      if (it != im.mode_names.end()) stopped[static_cast<size_t>(it - im.mode_names.begin())] = true;
    }
  };
  for (const auto& [s, r] : done) account(r);
  const int wanted = static_cast<int>(slots.size());

  // Shard f is written once every slot of it is done.
  auto shard_ready = [&](int f) {
    for (int k = f * per_shard; k < std::min<int>((f + 1) * per_shard, wanted); ++k)
      if (!done.count(slots[static_cast<size_t>(k)])) return false;
    return true;
  };
  auto write_shard = [&](int f) {
    std::vector<EpisodeSource> sources;
    for (int k = f * per_shard; k < std::min<int>((f + 1) * per_shard, wanted); ++k) {
      const int s = slots[static_cast<size_t>(k)];
      const auto it = done.find(s);
      if (it != done.end() && it->second.accepted) sources.push_back({dir.pending_file(s), "demo_" + std::to_string(s)});
    }
    assemble_shard(dir.shard_file(f), sources, env_args);
    shard_written[static_cast<size_t>(f)] = true;
    for (const EpisodeSource& e : sources) fs::remove(e.file, ec);
  };
  for (int f = 0; f < shard_files; ++f)  // a kill between a shard's last slot and its writing
    if (!shard_written[static_cast<size_t>(f)] && shard_ready(f)) write_shard(f);

  // Work: the slots not done, in order; workers take the next one whose mode is not stopped.
  std::mutex mutex;
  std::condition_variable ready, room;
  std::deque<Finished> queue;
  size_t next = 0;
  std::vector<int> remaining;
  for (const int s : slots)
    if (!done.count(s)) remaining.push_back(s);
  bool writer_failed = false;
  std::exception_ptr error;
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const size_t depth = static_cast<size_t>(o.workers) + 1;
  const bool previews = o.previews;
  auto stop_requested = [&] { return o.stop != nullptr && o.stop->load(); };

  // Consecutive worker faults per plugin ("kind:name", and "@mode" for a mode's own plugins):
  // reset by an attempt that finishes, a plugin reaching o.max_crashes is stopped.
  std::map<std::string, int> faults;
  auto worker = [&](const std::function<Attempt(int slot, int mi, std::uint64_t seed)>& attempt) {
    for (;;) {
      int slot = -1;
      {
        std::lock_guard<std::mutex> lock(mutex);
        while (next < remaining.size() && stopped[static_cast<size_t>(mode_of[static_cast<size_t>(remaining[next])])]) ++next;
        if (next >= remaining.size() || writer_failed || error || stop_requested()) return;
        slot = remaining[next++];
      }
      const int mi = mode_of[static_cast<size_t>(slot)];
      const std::string& mode = im.mode_names[static_cast<size_t>(mi)];
      Finished fin;
      fin.record.slot = slot;
      fin.record.mode = mode;
      bool abandoned = false;
      for (int r = 0; r < o.max_attempts; ++r) {
        if (r > 0 && stop_requested()) {
          abandoned = true;  // the slot is redone from its first seed on resume
          break;
        }
        const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(slot) * kSeedStride + static_cast<std::uint64_t>(r);
        Attempt a = attempt(slot, mi, seed);
        ++fin.record.attempts;
        fin.record.seed = seed;
        if (a.fault) {
          const WorkerFault& wf = *a.fault;
          const std::string reason = wf.text(o.limits);
          ++fin.record.rejections[reason];
          // A mode's own plugins (or an unknown one) stop the mode; the shared ones stop the run.
          const bool of_mode = wf.plugin.empty() || wf.plugin_kind == FailureMode::kKind || wf.plugin_kind == RewardCurve::kKind;
          const std::string key = (wf.plugin.empty() ? "?" : wf.plugin_kind + ":" + wf.plugin) + (of_mode ? "@" + mode : "");
          int n = 0;
          {
            std::lock_guard<std::mutex> lock(mutex);
            n = ++faults[key];
          }
          if (n < o.max_crashes) continue;
          const std::string who = wf.plugin.empty() ? "a plugin of mode '" + mode + "' (not on the stack)"
                                                    : "plugin '" + wf.plugin + "' (" + wf.plugin_kind + ", " + wf.library + ")";
          const std::string text = who + " failed " + std::to_string(n) + " attempts in a row, the last in episode slot " +
                                   std::to_string(slot) + " (seed " + std::to_string(seed) + "): " + reason;
          if (!of_mode) {
            std::lock_guard<std::mutex> lock(mutex);
            if (!error)
              error = std::make_exception_ptr(RunError(text + "; the run is stopped (every episode committed so far is kept; "
                                                              "--resume continues once the plugin is fixed)"));
            ready.notify_all();
            return;
          }
          fin.record.stopped = "stopped: " + text;
          std::lock_guard<std::mutex> lock(mutex);
          stopped[static_cast<size_t>(mi)] = true;
          break;
        }
        {
          std::lock_guard<std::mutex> lock(mutex);
          for (auto it = faults.begin(); it != faults.end();) {
            const size_t at = it->first.find('@');
            if (at == std::string::npos || it->first.compare(at + 1, std::string::npos, mode) == 0) it = faults.erase(it);
            else ++it;
          }
        }
        add_times(fin.record.times, a.record.times);
        if (a.record.accepted) {
          fin.record.accepted = true;
          fin.record.frames = a.record.frames;
          fin.instruction = a.instruction;
          fin.prewritten = a.prewritten;
          fin.episode = std::move(a.episode);
          break;
        }
        for (const auto& [why, k] : a.record.rejections) fin.record.rejections[why] += k;
      }
      if (abandoned) continue;
      std::unique_lock<std::mutex> lock(mutex);
      room.wait(lock, [&] { return queue.size() < depth || writer_failed; });
      if (writer_failed) return;
      queue.push_back(std::move(fin));
      ready.notify_one();
    }
  };
  auto guarded = [&](const std::function<Attempt(int, int, std::uint64_t)>& attempt) {
    try {
      worker(attempt);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      ready.notify_all();
    }
  };
  const std::string previews_dir = previews ? (out / "previews").string() : "";
  // Thread isolation: plugin sets made, used and destroyed in the worker's thread (GL contexts
  // are per thread); worker 0 uses the one the constructor made.
  auto thread_worker = [&](int w) {
    std::unique_ptr<Impl::PluginSet> own;
    Impl::PluginSet* set = nullptr;
    try {
      if (w == 0) {
        if (!im.first) im.first = im.make_set();
        set = im.first.get();
      } else {
        own = im.make_set();
        set = own.get();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      return;
    }
    const EpisodeRunner runner(im.factory, im.episode);
    guarded([&](int slot, int mi, std::uint64_t seed) {
      Attempt a;
      a.episode = im.attempt(*set, runner, slot, mi, seed, previews_dir);
      a.record = attempt_record(slot, im.mode_names[static_cast<size_t>(mi)], seed, a.episode);
      a.instruction = a.episode.record.instruction;
      return a;
    });
  };
  // Process isolation: this thread supervises one worker process.
  std::atomic<int> restarts{0};
  auto process_worker = [&](int) {
    ProcessAttempts p(o.worker_command, o.limits, settings.config_digest, restarts);
    guarded([&](int slot, int mi, std::uint64_t seed) {
      return p.run(slot, mi, seed, dir.pending_file(slot) + ".tmp", previews_dir);
    });
  };

  // The writer: commits each finished slot (pending file, then journal line), writes shards as
  // they fill, reports progress.
  int running = o.workers;
  double writing = 0;
  std::thread writer([&] {
    try {
      for (;;) {
        Finished fin;
        {
          std::unique_lock<std::mutex> lock(mutex);
          ready.wait(lock, [&] { return !queue.empty() || running == 0; });
          if (queue.empty()) break;
          fin = std::move(queue.front());
          queue.pop_front();
          room.notify_all();
        }
        const auto w0 = std::chrono::steady_clock::now();
        std::string line;
        const SlotRecord& r = fin.record;
        if (r.accepted) {
          const std::string file = dir.pending_file(r.slot);
          if (!fin.prewritten) {
            {
              Hdf5ShardWriter w(file + ".tmp", env_args);
              w.write(r.slot, fin.episode, digest);
            }
            sync_file(file + ".tmp");
          }
          fs::rename(file + ".tmp", file, ec);
          if (ec) throw RunError("cannot write '" + file + "': " + ec.message());
          line = "slot " + std::to_string(r.slot) + " seed " + std::to_string(r.seed) + " " + r.mode + ": accepted, " +
                 std::to_string(r.frames) + " frames, \"" + fin.instruction + "\"";
        } else {
          line = "slot " + std::to_string(r.slot) + " " + r.mode + ": given up after " + std::to_string(r.attempts) +
                 " attempts" + (r.stopped.empty() ? "" : "; mode " + r.stopped);
        }
        dir.append(r);
        {
          std::lock_guard<std::mutex> lock(mutex);
          account(r);
          done[r.slot] = r;
        }
        const int f = position.at(r.slot) / per_shard;
        if (!shard_written[static_cast<size_t>(f)] && shard_ready(f)) write_shard(f);
        writing += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
        stats.rss_last_mb = resident_mb();
        if (stats.rss_first_mb == 0) stats.rss_first_mb = stats.rss_last_mb;
        stats.wall_seconds = elapsed();
        if (progress)
          progress({stats.accepted, wanted, stats.attempts, stats.attempts - stats.accepted, stats.wall_seconds, line});
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      writer_failed = true;
      room.notify_all();
    }
  });

  if (o.workers > 1 && !std::getenv("LP_NUM_THREADS")) {  // (read by the worker processes too)
    // llvmpipe (Mesa's CPU rasteriser) starts a thread per core for every context; with a worker
    // per core those threads only contend. Read when the first context of a worker is made.
    ::setenv("LP_NUM_THREADS", "1", 0);
  }
  std::vector<std::thread> threads;
  for (int w = 1; w < o.workers; ++w)
    threads.emplace_back([&, w] {
      if (process) process_worker(w);
      else thread_worker(w);
      std::lock_guard<std::mutex> lock(mutex);
      --running;
      ready.notify_all();
    });
  if (process) process_worker(0);
  else thread_worker(0);
  {
    std::lock_guard<std::mutex> lock(mutex);
    --running;
    ready.notify_all();
  }
  for (auto& t : threads) t.join();
  writer.join();
  stats.writing_seconds = writing;
  stats.wall_seconds = elapsed();
  stats.worker_restarts = restarts.load();
  rusage usage{};
  if (::getrusage(RUSAGE_SELF, &usage) == 0)
    stats.rss_peak_mb = std::max(stats.rss_last_mb, static_cast<double>(usage.ru_maxrss) / 1024.0);
  if (process && ::getrusage(RUSAGE_CHILDREN, &usage) == 0) stats.worker_peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  if (error) {
    settings.status = "incomplete";
    dir.write_settings(settings);
    std::rethrow_exception(error);
  }

  const bool all_done = done.size() == slots.size();
  bool any_stopped = false;
  for (bool b : stopped) any_stopped = any_stopped || b;
  // Final: every slot is done or belongs to a stopped mode, so no later resume can add to a shard.
  bool final = true;
  for (const int s : slots)
    if (!done.count(s) && !stopped[static_cast<size_t>(mode_of[static_cast<size_t>(s)])]) final = false;
  stats.interrupted = !final;
  if (final) {
    // Every slot that will ever be done is done: write the shards still open (a stopped mode
    // leaves gaps in them).
    for (int f = 0; f < shard_files; ++f)
      if (!shard_written[static_cast<size_t>(f)]) write_shard(f);
    fs::remove(out / "pending", ec);
  }
  settings.status = all_done ? "complete" : stats.interrupted ? "interrupted" : "incomplete";
  dir.write_settings(settings);
  write_file_atomic((out / "stats.json").string(), stats_json(stats));
  write_file_atomic((out / "stats.md").string(), stats_markdown(stats));
  if (any_stopped && final) {
    std::string text;
    for (const auto& [name, m] : stats.modes)
      if (!m.stopped.empty()) text += (text.empty() ? "" : "; ") + ("mode '" + name + "' " + m.stopped);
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
       << ", \"target\": " << m.target << ", \"seconds\": " << m.seconds
       << ", \"physics_seconds\": " << m.physics_seconds << ", \"stopped\": \"" << m.stopped << "\", \"rejections\": {";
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
     << ",\n  \"median_plan_ms\": " << 1000 * median(t.plan_seconds) << ",\n  \"steps\": " << t.steps
     << ",\n  \"renders\": " << t.renders << ",\n  \"memory_mb\": {\"after_first_episode\": " << s.rss_first_mb
     << ", \"after_last_episode\": " << s.rss_last_mb << ", \"peak\": " << s.rss_peak_mb
     << ", \"worker_process_peak\": " << s.worker_peak_mb << "},\n  \"isolation\": \"" << s.isolation
     << "\",\n  \"worker_restarts\": " << s.worker_restarts << "\n}\n";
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
     << 1000 * median(t.plan_seconds) << " ms over " << t.plans << " requests. Stage times are summed over "
        "workers; " << t.steps << " physics steps, " << t.renders << " images rendered.\n";
  if (s.rss_peak_mb > 0)
    os << "\nResident memory: " << s.rss_first_mb << " MB after the first episode, " << s.rss_last_mb
       << " MB after the last, peak " << s.rss_peak_mb << " MB.\n";
  if (s.isolation == "process")
    os << "\nWorkers ran as processes: the largest peaked at " << s.worker_peak_mb << " MB; " << s.worker_restarts
       << " were started again after a fault.\n";
  return os.str();
}

}  // namespace densereward
