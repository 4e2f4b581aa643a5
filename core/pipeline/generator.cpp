#include "core/pipeline/generator.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "core/common/files.h"
#include "core/common/tab_lines.h"
#include "core/dataset/hdf5_writer.h"
#include "core/pipeline/attempt_source.h"
#include "core/pipeline/committer.h"
#include "core/pipeline/fault_policy.h"
#include "core/pipeline/plugin_set.h"
#include "core/pipeline/slot_plan.h"
#include "core/scene/world_factory.h"

namespace fs = std::filesystem;

namespace densereward {

struct Generator::Impl {
  const PipelineConfig& config;
  PluginRegistry& registry;
  WorldFactory factory;
  EpisodeOptions episode;
  std::string source;
  ModeMix mix;
  std::unique_ptr<PluginSet> first;  // made by the constructor (it checks the config); worker 0 uses it
  std::mutex create_mutex;

  Impl(const PipelineConfig& cfg, PluginRegistry& reg)
      : config(cfg), registry(reg), factory(cfg.world()), episode(episode_options(cfg.require("episode").extras)) {
    check_frame_rate(episode, factory.control_hz());
    for (const std::string& w : factory.library().warnings()) std::cerr << "warning: " << w << "\n";
    source = cfg.require("physics").plugin;
    if (cfg.slot_list("modes").empty())
      throw ConfigError(cfg.source() + ": generate needs a 'modes' list, e.g. 'modes: [{ plugin: success }]'");
    mix.config = cfg.source();
    double total = 0;
    for (const ConfigBlock& b : cfg.slot_list("modes")) {
      mix.names.push_back(b.label());
      origins[b.label()] = {b.plugin, b.factory->library_path, sha256_file(b.factory->library_path)};
      mix.weights.push_back(b.extras.get_double("weight"));
      total += mix.weights.back();
    }
    if (total <= 0)
      throw ConfigError(cfg.source() + ": the weights of 'modes' sum to zero; give at least one mode a weight > 0");
    first = make_set();
  }

  std::unique_ptr<PluginSet> make_set() {
    std::lock_guard<std::mutex> lock(create_mutex);
    return make_plugin_set(config, registry);
  }

  // What every episode file of this config carries.
  EpisodeFiles files(const std::string& previews_dir) const {
    return EpisodeFiles{env_args_json(config.digest(), source, episode.frame_hz), config.digest(), previews_dir,
                        episode.frame_hz, origins};
  }
  std::map<std::string, PluginOrigin> origins;  // each mode's plugin, by label
};

Generator::Generator(const PipelineConfig& config, PluginRegistry& registry)
    : impl_(std::make_unique<Impl>(config, registry)) {}
Generator::~Generator() = default;

namespace {

// An answer to the supervisor; throws when it is gone.
void answer(int fd, const std::string& line) {
  if (!write_all(fd, line + "\n")) throw RunError(std::string("worker: cannot write to the supervisor: ") + std::strerror(errno));
}

// The isolation the options ask for; throws ConfigError for options out of range.
std::string checked_isolation(const GenerateOptions& o) {
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
    throw ConfigError("--shard " + std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count) +
                      ": K must be in 0.." + std::to_string(o.shard_count - 1) + " for N = " + std::to_string(o.shard_count));
  if (o.max_attempts < 1 || o.max_attempts > SlotPlan::kMaxAttempts)
    throw ConfigError("--max-attempts must be in 1.." + std::to_string(SlotPlan::kMaxAttempts));
  if (o.workers < 1) throw ConfigError("--workers must be at least 1");
  const std::string isolation =
      !o.isolation.empty() ? o.isolation : o.workers > 1 && !o.worker_command.empty() ? "process" : "thread";
  if (isolation != "thread" && isolation != "process")
    throw ConfigError("--isolation: '" + isolation + "' is neither 'thread' nor 'process'");
  if (isolation == "process" && o.worker_command.empty())
    throw ConfigError("--isolation process: no command to start worker processes with (the densereward CLI sets it)");
  if (o.max_crashes < 1) throw ConfigError("--max-crashes must be at least 1");
  return isolation;
}

RunSettings settings_of(const GenerateOptions& o, const std::string& digest, const std::string& source, int slots) {
  RunSettings s;
  s.config_digest = digest;
  s.source = source;
  s.episodes = o.episodes_per_mode > 0 ? 0 : o.episodes;
  s.episodes_per_mode = o.episodes_per_mode;
  s.seed = o.seed;
  s.episodes_per_shard = o.episodes_per_shard;
  s.previews = o.previews;
  s.max_attempts = o.max_attempts;
  s.shard_index = o.shard_index;
  s.shard_count = o.shard_count;
  s.slots = slots;
  for (const std::string& m : o.modes) s.modes += (s.modes.empty() ? "" : ",") + m;
  return s;
}

// Readies the output directory: a resume checks that the run there had these settings and
// returns its journal; a fresh run refuses (or with --overwrite clears) a directory in use.
std::vector<SlotRecord> prepare_directory(RunDirectory& dir, const GenerateOptions& o, RunSettings& settings,
                                          const PipelineConfig& config) {
  const fs::path out(o.out_dir);
  std::vector<SlotRecord> journal;
  if (o.resume) {
    const RunSettings before = dir.read_settings();
    std::vector<std::string> diff = settings_differences(before, settings);
    if (before.config_digest != settings.config_digest) {
      std::ifstream in(out / "config.yaml");
      std::stringstream old_yaml;
      old_yaml << in.rdbuf();
      for (const auto& d : config_differences(old_yaml.str(), config.effective_yaml())) diff.push_back(d);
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
  write_file_atomic((out / "config.yaml").string(), config.effective_yaml());
  settings.status = "running";
  dir.write_settings(settings);
  return journal;
}

// The slots in flight. Workers take the next slot not done whose mode is not stopped and try its
// seeds on their attempt source; the writer thread commits each finished slot, updates the
// statistics and reports progress. The first error (a worker's, the writer's, a plugin that the
// fault policy stops the run for) ends the loop; the run then rethrows it.
class SlotLoop {
 public:
  SlotLoop(const GenerateOptions& o, const SlotPlan& plan, const std::vector<std::string>& mode_names,
           Committer& committer, GenerationStats& stats, const std::function<void(const Progress&)>& progress)
      : o_(o), plan_(plan), names_(mode_names), committer_(committer), stats_(stats), progress_(progress),
        faults_(o.max_crashes, o.limits), stopped_(mode_names.size(), false),
        depth_(static_cast<size_t>(o.workers) + 1), running_(o.workers) {
    for (const int s : plan_.slots) ++stats_.modes[names_[static_cast<size_t>(plan_.mode_of[static_cast<size_t>(s)])]].target;
    for (const auto& [s, r] : committer_.done()) account(r);
    for (const int s : plan_.slots)
      if (!committer_.done().count(s)) remaining_.push_back(s);
  }

  // One worker thread's loop; any exception becomes the run's error.
  void work(AttemptSource& source) {
    try {
      for (int slot; next_slot(slot);) {
        std::optional<Finished> fin = run_slot(source, slot);
        if (!fin) continue;
        std::unique_lock<std::mutex> lock(mutex_);
        room_.wait(lock, [&] { return queue_.size() < depth_ || writer_failed_; });
        if (writer_failed_) return;
        queue_.push_back(std::move(*fin));
        ready_.notify_one();
      }
    } catch (...) {
      fail(std::current_exception());
    }
  }
  void fail(std::exception_ptr e) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!error_) error_ = e;
    ready_.notify_all();
  }
  void worker_done() {
    std::lock_guard<std::mutex> lock(mutex_);
    --running_;
    ready_.notify_all();
  }
  void writer();

  [[nodiscard]] std::exception_ptr error() const { return error_; }
  [[nodiscard]] bool stopped(int mode) const { return stopped_[static_cast<size_t>(mode)]; }
  [[nodiscard]] bool any_stopped() const { return std::find(stopped_.begin(), stopped_.end(), true) != stopped_.end(); }
  [[nodiscard]] double writing_seconds() const { return writing_; }
  [[nodiscard]] double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  bool stop_requested() const { return o_.stop != nullptr && o_.stop->load(); }
  bool next_slot(int& slot) {
    std::lock_guard<std::mutex> lock(mutex_);
    while (next_ < remaining_.size() && stopped_[static_cast<size_t>(plan_.mode_of[static_cast<size_t>(remaining_[next_])])])
      ++next_;
    if (next_ >= remaining_.size() || writer_failed_ || error_ || stop_requested()) return false;
    slot = remaining_[next_++];
    return true;
  }
  std::optional<Finished> run_slot(AttemptSource& source, int slot);
  // Counts the attempts (of any slot, in the order they finish) that an engine refused to build with
  // one and the same message; true when that reaches kSameBuildErrorSeeds. Any other outcome resets it.
  bool build_error_everywhere(const Attempt& a) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string key = a.record.rejections.size() == 1 ? a.record.rejections.begin()->first : "";
    if (a.record.accepted ||
        (key.rfind(kPhysicsBuildFailed, 0) != 0 && key.rfind(kRendererBuildFailed, 0) != 0)) {
      build_error_.clear();
      build_error_count_ = 0;
      return false;
    }
    if (key != build_error_) build_error_ = key, build_error_count_ = 0;
    return ++build_error_count_ >= kSameBuildErrorSeeds;
  }
  // A finished slot in the statistics; a slot given up stops its mode.
  void account(const SlotRecord& r) {
    add_slot(stats_, r);
    if (r.accepted) return;
    const auto it = std::find(names_.begin(), names_.end(), r.mode);
    if (it != names_.end()) stopped_[static_cast<size_t>(it - names_.begin())] = true;
  }

  const GenerateOptions& o_;
  const SlotPlan& plan_;
  const std::vector<std::string>& names_;
  Committer& committer_;
  GenerationStats& stats_;
  const std::function<void(const Progress&)>& progress_;
  FaultPolicy faults_;
  std::mutex mutex_;
  std::condition_variable ready_, room_;
  std::deque<Finished> queue_;
  std::vector<int> remaining_;
  size_t next_ = 0;
  std::vector<bool> stopped_;
  const size_t depth_;
  int running_;
  bool writer_failed_ = false;
  std::string build_error_;
  int build_error_count_ = 0;
  std::exception_ptr error_;
  double writing_ = 0;
  const std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

// Tries the slot's seeds until one is accepted, the attempts run out or a fault stops its mode;
// nullopt when the slot was abandoned (a stop request: it is redone from its first seed on resume)
// or the fault policy stopped the run.
std::optional<Finished> SlotLoop::run_slot(AttemptSource& source, int slot) {
  const int mi = plan_.mode_of[static_cast<size_t>(slot)];
  const std::string& mode = names_[static_cast<size_t>(mi)];
  Finished fin;
  fin.record.slot = slot;
  fin.record.mode = mode;
  bool repeat = false;  // the seed in hand was lost to a fault once and is tried again
  for (int r = 0; r < o_.max_attempts; ++r) {
    if (r > 0 && stop_requested()) return std::nullopt;
    const std::uint64_t seed = plan_.seed_of(slot, r);
    Attempt a = source.run(slot, mi, seed);
    ++fin.record.attempts;
    fin.record.seed = seed;
    if (a.fault) {
      const FaultPolicy::Decision d = faults_.on_fault(*a.fault, mode, slot, seed, repeat);
      ++fin.record.rejections[d.reason];
      if (d.action == FaultPolicy::Action::kRetry) {
        // The same seed once more, so that a crash the seed did not cause leaves the slot's
        // episode as it would have been; a seed that crashes twice gives way to the next one.
        repeat = !repeat;
        if (repeat) --r;
        continue;
      }
      if (d.action == FaultPolicy::Action::kStopRun) {
        fail(std::make_exception_ptr(RunError(d.text + "; the run is stopped (every episode committed so far is kept; "
                                                       "--resume continues once the plugin is fixed)")));
        return std::nullopt;
      }
      fin.record.stopped = "stopped: " + d.text;
      std::lock_guard<std::mutex> lock(mutex_);
      stopped_[static_cast<size_t>(mi)] = true;
      break;
    }
    faults_.on_finished(mode);
    if (build_error_everywhere(a)) {
      fail(std::make_exception_ptr(RunError(
          "the world was refused on " + std::to_string(kSameBuildErrorSeeds) + " seeds in a row with the same error: " +
          a.record.rejections.begin()->first + "; no seed changes that, so the run is stopped (every episode "
          "committed so far is kept; fix the config, then --resume)")));
      return std::nullopt;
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
    for (const auto& [why, detail] : a.record.rejection_details) fin.record.rejection_details[why] = detail;
  }
  return fin;
}

void SlotLoop::writer() {
  try {
    for (;;) {
      Finished fin;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        ready_.wait(lock, [&] { return !queue_.empty() || running_ == 0; });
        if (queue_.empty()) break;
        fin = std::move(queue_.front());
        queue_.pop_front();
        room_.notify_all();
      }
      const auto w0 = std::chrono::steady_clock::now();
      const std::string line = committer_.commit(fin);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        account(fin.record);
      }
      writing_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      stats_.rss_last_mb = resident_mb();
      if (stats_.rss_first_mb == 0) stats_.rss_first_mb = stats_.rss_last_mb;
      stats_.wall_seconds = elapsed();
      const int wanted = static_cast<int>(plan_.slots.size());
      if (progress_)
        progress_({stats_.accepted, wanted, stats_.attempts, stats_.attempts - stats_.accepted, stats_.wall_seconds, line});
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!error_) error_ = std::current_exception();
    writer_failed_ = true;
    room_.notify_all();
  }
}

// Resident memory and worker restarts into the statistics, once the workers are done.
void record_resources(GenerationStats& stats, bool process) {
  rusage usage{};
  if (::getrusage(RUSAGE_SELF, &usage) == 0)
    stats.rss_peak_mb = std::max(stats.rss_last_mb, static_cast<double>(usage.ru_maxrss) / 1024.0);
  if (process && ::getrusage(RUSAGE_CHILDREN, &usage) == 0) stats.worker_peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
}

// After the workers: the shards still open once no slot can be added, run.json's status and the
// statistics files; throws when a mode was stopped before its target (what was written stays).
GenerationStats finish(RunDirectory& dir, RunSettings& settings, const SlotPlan& plan, Committer& committer,
                       const SlotLoop& loop, GenerationStats& stats) {
  const std::map<int, SlotRecord>& done = committer.done();
  const bool all_done = done.size() == plan.slots.size();
  // Final: every slot is done or belongs to a stopped mode, so no later resume can add to a shard.
  bool final = true;
  for (const int s : plan.slots)
    if (!done.count(s) && !loop.stopped(plan.mode_of[static_cast<size_t>(s)])) final = false;
  stats.interrupted = !final;
  const fs::path out(dir.dir());
  if (final) {
    committer.write_open_shards();
    std::error_code ec;
    fs::remove(out / "pending", ec);
  }
  settings.status = all_done ? "complete" : stats.interrupted ? "interrupted" : "incomplete";
  dir.write_settings(settings);
  write_file_atomic((out / "stats.json").string(), stats_json(stats));
  write_file_atomic((out / "stats.md").string(), stats_markdown(stats));
  if (loop.any_stopped() && final) {
    std::string text;
    for (const auto& [name, m] : stats.modes)
      if (!m.stopped.empty()) text += (text.empty() ? "" : "; ") + ("mode '" + name + "' " + m.stopped);
    throw RunError("the dataset is incomplete (" + std::to_string(stats.accepted) + " of " +
                   std::to_string(plan.slots.size()) + " episodes written, every one readable): " + text);
  }
  return stats;
}

}  // namespace

int Generator::serve(int in_fd, int out_fd) {
  Impl& im = *impl_;
  if (!im.first) im.first = im.make_set();
  install_fault_reporter(out_fd, im.first->libraries);
  FILE* in = ::fdopen(in_fd, "r");
  if (!in) throw RunError(std::string("worker: cannot read the supervisor's pipe: ") + std::strerror(errno));
  answer(out_fd, "ready\t" + im.config.digest());
  const EpisodeRunner runner(im.factory, im.episode);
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
      const EpisodeResult ep = run_attempt(*im.first, runner, mi, seed, im.source);
      const SlotRecord r = attempt_record(slot, im.mix.names[static_cast<size_t>(mi)], seed, ep);
      if (ep.accepted) write_episode_files(f[4], slot, ep, im.files(f[5] == "-" ? "" : f[5]));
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

GenerationStats Generator::run(const GenerateOptions& o, const std::function<void(const Progress&)>& progress) {
  Impl& im = *impl_;
  const std::string isolation = checked_isolation(o);
  const bool process = isolation == "process";
  const SlotPlan plan = make_slot_plan(mode_targets(im.mix, o.episodes, o.episodes_per_mode, o.modes), o.seed,
                                       o.shard_index, o.shard_count);
  RunSettings settings = settings_of(o, im.config.digest(), im.source, static_cast<int>(plan.mode_of.size()));
  RunDirectory dir(o.out_dir);
  const fs::path out(o.out_dir);
  std::vector<SlotRecord> journal = prepare_directory(dir, o, settings, im.config);
  const std::string previews_dir = o.previews ? (out / "previews").string() : "";
  Committer committer(dir, plan, o.episodes_per_shard, im.files(previews_dir));
  committer.restore(std::move(journal));

  GenerationStats stats;
  stats.source = im.source;
  stats.isolation = isolation;
  stats.resumed_slots = static_cast<int>(committer.done().size());
  if (process) im.first.reset();  // the workers' plugins live in their processes
  SlotLoop loop(o, plan, im.mix.names, committer, stats, progress);

  std::atomic<int> restarts{0};
  auto worker = [&](int w) {
    if (process) {
      ProcessAttempts source(o.worker_command, o.limits, settings.config_digest, restarts,
                             [&](int slot) { return dir.pending_file(slot) + ".tmp"; }, previews_dir);
      loop.work(source);
    } else {
      // Plugin sets are made, used and destroyed in the worker's thread (GL contexts are per
      // thread); worker 0 uses the one the constructor made.
      try {
        std::unique_ptr<PluginSet> own = w == 0 ? nullptr : im.make_set();
        if (w == 0 && !im.first) im.first = im.make_set();
        ThreadAttempts source(w == 0 ? *im.first : *own, im.factory, im.episode, im.source);
        loop.work(source);
      } catch (...) {
        loop.fail(std::current_exception());
      }
    }
    loop.worker_done();
  };
  std::thread writer([&] { loop.writer(); });
  if (o.workers > 1 && !std::getenv("LP_NUM_THREADS")) {  // (read by the worker processes too)
    // llvmpipe (Mesa's CPU rasteriser) starts a thread per core for every context; with a worker
    // per core those threads only contend. Read when the first context of a worker is made.
    ::setenv("LP_NUM_THREADS", "1", 0);
  }
  std::vector<std::thread> threads;
  for (int w = 1; w < o.workers; ++w) threads.emplace_back(worker, w);
  worker(0);
  for (auto& t : threads) t.join();
  writer.join();
  stats.writing_seconds = loop.writing_seconds();
  stats.wall_seconds = loop.elapsed();
  stats.worker_restarts = restarts.load();
  record_resources(stats, process);
  if (loop.error()) {
    // The run's own error is the one reported: recording the status may fail for the same reason
    // (a full disk), and must not replace it.
    settings.status = "incomplete";
    try {
      dir.write_settings(settings);
    } catch (const RunError&) {
    }
    std::rethrow_exception(loop.error());
  }
  return finish(dir, settings, plan, committer, loop, stats);
}

}  // namespace densereward
