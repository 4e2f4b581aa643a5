// Where a `generate` run's attempts run. One interface, two places:
//   ThreadAttempts   in the calling thread, with that worker's own plugin set;
//   ProcessAttempts  in a worker process (`densereward worker CONFIG`), started on first use and
//                    again after a fault; the process writes an accepted episode's files itself.
// The slot loop (generator.cpp) asks a source for one attempt at a time and does not care which.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/episode/episode_runner.h"
#include "core/pipeline/plugin_set.h"
#include "core/pipeline/run_directory.h"
#include "core/pipeline/worker_process.h"

namespace densereward {

// One attempt as a source hands it to the slot loop.
struct Attempt {
  EpisodeResult episode;     // thread isolation: the episode itself
  SlotRecord record;         // this attempt alone: accepted, frames, rejections, times
  std::string instruction;
  bool prewritten = false;   // process isolation: the worker wrote the pending file's .tmp itself
  std::optional<WorkerFault> fault;  // the worker process died, timed out or ran out of memory
};

class AttemptSource {
 public:
  virtual ~AttemptSource() = default;
  virtual Attempt run(int slot, int mode_index, std::uint64_t seed) = 0;
};

// The record of one attempt, which the slot loop adds up into its slot's.
SlotRecord attempt_record(int slot, const std::string& mode, std::uint64_t seed, const EpisodeResult& ep);

// One episode of mode `mode_index` with `seed` on a worker's plugins, stamped with its source.
EpisodeResult run_attempt(PluginSet& set, const EpisodeRunner& runner, int mode_index, std::uint64_t seed,
                          const std::string& source);

class ThreadAttempts : public AttemptSource {
 public:
  ThreadAttempts(PluginSet& set, const WorldFactory& factory, const EpisodeOptions& options, std::string source)
      : set_(set), runner_(factory, options), source_(std::move(source)) {}
  Attempt run(int slot, int mode_index, std::uint64_t seed) override;

 private:
  PluginSet& set_;
  const EpisodeRunner runner_;
  std::string source_;
};

class ProcessAttempts : public AttemptSource {
 public:
  // `pending_tmp(slot)`: where the worker writes an accepted episode; `previews_dir` ("" for
  // none): where it writes the previews; `digest`: the config the worker must have loaded.
  ProcessAttempts(std::vector<std::string> argv, WorkerLimits limits, std::string digest, std::atomic<int>& restarts,
                  std::function<std::string(int)> pending_tmp, std::string previews_dir)
      : argv_(std::move(argv)), limits_(limits), digest_(std::move(digest)), restarts_(restarts),
        pending_tmp_(std::move(pending_tmp)), previews_dir_(std::move(previews_dir)) {}
  Attempt run(int slot, int mode_index, std::uint64_t seed) override;

 private:
  void start();

  std::vector<std::string> argv_;
  WorkerLimits limits_;
  std::string digest_;
  std::atomic<int>& restarts_;
  std::function<std::string(int)> pending_tmp_;
  std::string previews_dir_;
  std::unique_ptr<WorkerProcess> process_;
  bool started_ = false;
};

}  // namespace densereward
