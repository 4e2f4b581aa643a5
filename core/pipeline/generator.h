// Generator: the `generate` job. The dataset is a list of episode slots fixed before anything
// runs: slot s has a mode (modes interleaved by their targets) and tries seeds
// seed + s * 1000 + r for r = 0, 1, ... until one is accepted. A slot's episode thus depends on
// nothing but s, so the dataset is the same whatever the number of workers, however the slots are
// split into shards (`--shard K/N` takes the slots with s % N == K), and after any number of
// kills and resumes. Each worker owns its plugin instances; one writer thread commits finished
// slots (see run_directory.h) and joins them into HDF5 shards in slot order.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/config/pipeline_config.h"
#include "core/pipeline/episode_runner.h"
#include "core/pipeline/run_directory.h"
#include "core/pipeline/worker_process.h"
#include "core/plugin_loader/plugin_registry.h"

namespace densereward {

struct GenerateOptions {
  int episodes = 10;        // accepted episodes in all, split over the modes by weight
  int episodes_per_mode = 0; // when > 0: this many accepted episodes of every mode instead
  std::uint64_t seed = 1;
  std::string out_dir = "out";
  int episodes_per_shard = 50;
  bool previews = true;
  int max_attempts = 20;    // per episode slot; a slot that reaches it stops its mode
  int workers = 1;          // episodes run at once, each worker with its own plugin instances
  int shard_index = 0, shard_count = 1;  // this run makes the slots s with s % count == index
  bool resume = false;      // continue the run in out_dir (its settings and config must match)
  bool overwrite = false;   // replace a run or dataset already in out_dir
  std::vector<std::string> modes;  // only these of the config's modes (empty: all)
  const std::atomic<bool>* stop = nullptr;  // set (e.g. by SIGINT): finish the episodes in flight, then end
  // Where the workers' plugins run: "thread" (in this process), "process" (a child process per
  // worker, see worker_process.h), or "" for process when workers > 1 and worker_command is set.
  std::string isolation;
  std::vector<std::string> worker_command;  // argv starting `densereward worker` on this config
  WorkerLimits limits;                      // per worker process
  int max_crashes = 3;  // a plugin whose worker dies this many attempts in a row is stopped
};

struct ModeStats {
  int target = 0, accepted = 0, attempts = 0;
  std::string stopped;  // why the mode was stopped before its target, empty otherwise
  long frames = 0;
  std::map<std::string, int> rejections;
  double seconds = 0;          // every stage of its attempts (summed over workers)
  double physics_seconds = 0;  // the physics stage of its attempts
};

struct GenerationStats {
  std::string source;
  bool interrupted = false;  // ended by `stop` before every slot was done
  int resumed_slots = 0;     // slots found done in the directory when the run started
  int accepted = 0, attempts = 0;
  long frames = 0;
  double wall_seconds = 0;
  double writing_seconds = 0;  // HDF5 and previews, on the writer thread
  std::map<std::string, ModeStats> modes;  // by mode name
  std::map<std::string, int> rejections;   // by reason, all modes
  StageTimes times;                        // summed over attempts
  // Resident memory of the process (MB): after the first committed episode, after the last, and
  // its peak; a steady last/first ratio over a long run means nothing accumulates per episode.
  double rss_first_mb = 0, rss_last_mb = 0, rss_peak_mb = 0;
  double worker_peak_mb = 0;  // the largest worker process's peak (process isolation)
  std::string isolation;      // "thread" or "process"
  int worker_restarts = 0;    // worker processes started again after a fault
};

struct Progress {
  int accepted, target, attempts, rejected;
  double elapsed;
  std::string last;  // one line about the last attempt
};

class Generator {
 public:
  // Creates every plugin the config names; throws ConfigError / PluginLoadError.
  Generator(const PipelineConfig& config, PluginRegistry& registry);
  ~Generator();

  // Throws RunError on a write error (what was written stays readable) or when the retry bound is
  // reached.
  GenerationStats run(const GenerateOptions& options, const std::function<void(const Progress&)>& progress);

  // The worker side of process isolation: answers the supervisor's attempt requests read from
  // `in_fd` on `out_fd` until the supervisor closes the pipe. Returns the exit code.
  int serve(int in_fd, int out_fd);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Adds a finished slot to the statistics; a slot given up marks its mode stopped.
void add_slot(GenerationStats& stats, const SlotRecord& record);

// stats.json and stats.md text.
std::string stats_json(const GenerationStats& s);
std::string stats_markdown(const GenerationStats& s);

}  // namespace densereward
