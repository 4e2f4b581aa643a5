#include "core/workflows/generate.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "core/common/errors.h"
#include "core/common/tab_lines.h"
#include "core/dataset/hdf5_reader.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

const char* env(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? v : nullptr;
}

int to_int(const std::string& s, const std::string& what) {
  size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || s.empty()) throw ConfigError(what + ": '" + s + "' is not an integer");
  return v;
}

// Worker processes run `worker` of the context's executable on the same config, plugin paths and
// overrides.
std::vector<std::string> worker_command(const Context& ctx, const std::string& config) {
  if (ctx.worker_executable.empty()) return {};
  std::vector<std::string> argv{ctx.worker_executable};
  for (const std::string& p : ctx.plugin_paths()) {
    argv.push_back("--plugin-path");
    argv.push_back(fs::absolute(p).string());
  }
  argv.push_back("worker");
  argv.push_back(fs::absolute(config).string());
  for (const std::string& s : ctx.override_texts()) {
    argv.push_back("--set");
    argv.push_back(s);
  }
  return argv;
}

}  // namespace

std::pair<int, int> parse_shard(const std::string& spec) {
  int k = 0, n = 1;
  if (spec.empty()) return {0, 1};
  if (spec == "mpi") {
    // Set by the MPI launchers: Open MPI, then PMI (MPICH, Slurm's srun), then PMIx.
    const char* r = env("OMPI_COMM_WORLD_RANK");
    const char* c = env("OMPI_COMM_WORLD_SIZE");
    if (!r) { r = env("PMI_RANK"); c = env("PMI_SIZE"); }
    if (!r) { r = env("PMIX_RANK"); c = env("PMIX_SIZE") ? env("PMIX_SIZE") : env("OMPI_UNIVERSE_SIZE"); }
    if (!r || !c)
      throw ConfigError("--shard mpi: no MPI rank in the environment (OMPI_COMM_WORLD_RANK/SIZE, PMI_RANK/SIZE or "
                        "PMIX_RANK/SIZE); start it with mpirun");
    k = to_int(r, "--shard mpi: the rank");
    n = to_int(c, "--shard mpi: the world size");
  } else if (spec == "slurm") {
    const char* id = env("SLURM_ARRAY_TASK_ID");
    const char* count = env("SLURM_ARRAY_TASK_COUNT");
    if (!id || !count)
      throw ConfigError("--shard slurm: SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT are not set; submit it as a job "
                        "array (sbatch --array=0-N)");
    const char* min = env("SLURM_ARRAY_TASK_MIN");
    k = to_int(id, "--shard slurm: SLURM_ARRAY_TASK_ID") - (min ? to_int(min, "--shard slurm: SLURM_ARRAY_TASK_MIN") : 0);
    n = to_int(count, "--shard slurm: SLURM_ARRAY_TASK_COUNT");
  } else {
    const size_t slash = spec.find('/');
    if (slash == std::string::npos)
      throw ConfigError("--shard '" + spec + "': expected K/N (e.g. 0/4), 'mpi' or 'slurm'");
    k = to_int(spec.substr(0, slash), "--shard K/N: K");
    n = to_int(spec.substr(slash + 1), "--shard K/N: N");
  }
  if (n < 1) throw ConfigError("--shard " + spec + ": N must be at least 1, not " + std::to_string(n));
  if (k < 0 || k >= n)
    throw ConfigError("--shard " + spec + ": K = " + std::to_string(k) + " is out of range 0.." + std::to_string(n - 1));
  return {k, n};
}

GenerationStats generate(Context& ctx, GenerateRequest& r, const std::function<void(const Progress&)>& progress) {
  GenerateOptions& o = r.options;
  std::tie(o.shard_index, o.shard_count) = parse_shard(r.shard);
  if (!r.resume.empty()) {
    o.out_dir = r.resume;
    o.resume = true;
  }
  if (o.resume && o.overwrite) throw ConfigError("--resume and --overwrite exclude each other");
  if (o.shard_count > 1)
    o.out_dir = (fs::path(o.out_dir) / ("shard-" + std::to_string(o.shard_index) + "-of-" +
                                        std::to_string(o.shard_count))).string();
  PipelineConfig cfg = ctx.load(r.config);
  Generator generator(cfg, ctx.registry());
  o.worker_command = worker_command(ctx, r.config);
  if (o.stop == nullptr) o.stop = ctx.stop;
  return generator.run(o, progress);
}

bool ensure_dataset(Context& ctx, const std::string& config, const std::string& dir, int per_mode, std::uint64_t seed,
                    int workers, const std::function<void(const Progress&)>& progress) {
  std::error_code ec;
  if (fs::exists(fs::path(dir) / "stats.json", ec) && !shard_files(dir).empty()) return false;
  GenerateRequest r;
  r.config = config;
  r.options.episodes_per_mode = per_mode;
  r.options.seed = seed;
  r.options.out_dir = dir;
  r.options.previews = false;
  r.options.workers = workers;
  if (fs::exists(fs::path(dir) / "run.json", ec)) r.resume = dir;
  std::cerr << (r.resume.empty() ? "generating " : "resuming ") << dir << " from " << config << " (" << per_mode
            << " episodes per mode, seed " << seed << ")\n";
  const GenerationStats stats = generate(ctx, r, progress);
  if (stats.interrupted) throw RunError("generating " + dir + " was interrupted; run the same command again to continue");
  return true;
}

int serve_worker(Context& ctx, const std::string& config) {
  try {
    PipelineConfig cfg = ctx.load(config);
    Generator generator(cfg, ctx.registry());
    return generator.serve(3, 4);
  } catch (const std::exception& e) {
    // The supervisor shows this as the reason the worker could not start.
    const std::string line = "error\t" + one_field(e.what()) + "\n";
    if (::write(4, line.data(), line.size()) < 0) std::perror("worker");
    return 2;
  }
}

}  // namespace densereward
