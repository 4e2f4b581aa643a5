// The generate workflow: a pipeline config to a dataset directory (core/pipeline/generator.h
// does the work; this adds what a run is asked for by its front: a shard of a sharded run, a
// resume, worker processes started from Context::worker_executable).
#pragma once

#include <functional>
#include <string>
#include <utility>

#include "core/pipeline/generator.h"
#include "core/workflows/context.h"

namespace densereward {

struct GenerateRequest {
  std::string config;       // the pipeline YAML
  GenerateOptions options;  // options.out_dir: the run's directory (a shard's lies below it)
  std::string shard;        // "", "K/N", or "mpi" / "slurm": K and N from the launcher's environment
  std::string resume;       // a run directory to continue, or ""
};

// The shard a launcher gave this process: {K, N}; throws ConfigError naming what is missing.
std::pair<int, int> parse_shard(const std::string& spec);

// Runs the request. `options.out_dir` comes back as the directory written (a shard's own one);
// stats.interrupted is set when the context's stop flag ended the run early. Throws ConfigError/RunError
// (what was committed stays readable).
GenerationStats generate(Context& ctx, GenerateRequest& request, const std::function<void(const Progress&)>& progress);

// Makes the dataset in `dir` from `config` unless it is complete there already (an interrupted
// run there is resumed); returns whether it generated anything. Throws RunError when the run was
// stopped before it was complete.
bool ensure_dataset(Context& ctx, const std::string& config, const std::string& dir, int episodes_per_mode,
                    std::uint64_t seed, int workers, const std::function<void(const Progress&)>& progress);

// The process side of `generate --isolation process`: serves attempts on fds 3 (requests) and 4
// (answers). Returns the exit code.
int serve_worker(Context& ctx, const std::string& config);

}  // namespace densereward
