// Generator: the `generate` job, from a pipeline config to a dataset directory. Its parts, each in
// a file of its own:
//   slot_plan.h       the dataset as episode slots fixed before anything runs (modes, seeds, shards)
//   plugin_set.h      one worker's plugin instances
//   attempt_source.h  where attempts run: this thread, or a worker process
//   fault_policy.h    what a worker process's crash costs, and when a plugin is stopped
//   committer.h       every file the run writes: pending episodes, journal, shards, previews
//   generation_stats.h  the statistics (stats.json, stats.md)
// generator.cpp joins them: worker threads run slots, one writer thread commits them.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/config/pipeline_config.h"
#include "core/pipeline/generation_stats.h"
#include "core/episode/episode_runner.h"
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

}  // namespace densereward
