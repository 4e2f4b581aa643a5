// `densereward generate`, `merge`, `verify` and `inspect`.
#include <H5Cpp.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <tuple>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "core/cli/commands.h"
#include "core/common/files.h"
#include "core/common/tab_lines.h"
#include "core/config/pipeline_config.h"
#include "core/dataset/dataset_verify.h"
#include "core/dataset/hdf5_reader.h"
#include "core/pipeline/generator.h"
#include "core/pipeline/merge.h"
#include "core/pipeline/source_comparison.h"
#include "core/plugin_loader/plugin_registry.h"

namespace fs = std::filesystem;

namespace densereward::cli {

namespace {

std::atomic<bool> g_stop{false};

// First Ctrl-C: finish the episodes in flight, commit them and stop. A second one: stop now (what
// was committed stays; the episodes in flight are redone by --resume).
void on_interrupt(int) {
  if (g_stop.exchange(true)) {
    std::signal(SIGINT, SIG_DFL);
    std::raise(SIGINT);
  }
}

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

}  // namespace

int worker(const GlobalOptions& g, const std::string& file) {
  PluginRegistry registry(PluginRegistry::default_search_dirs(g.plugin_paths));
  std::vector<Override> overrides;
  for (const auto& s : g.overrides) overrides.push_back(parse_override(s));
  try {
    PipelineConfig cfg = PipelineConfig::load(file, overrides, registry);
    Generator generator(cfg, registry);
    return generator.serve(3, 4);
  } catch (const std::exception& e) {
    // The supervisor shows this as the reason the worker could not start.
    const std::string line = "error\t" + one_field(e.what()) + "\n";
    if (::write(4, line.data(), line.size()) < 0) std::perror("worker");
    return 2;
  }
}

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

int generate(const GlobalOptions& g, const std::string& file, GenerateOptions options, const std::string& shard,
             const std::string& resume) {
  std::tie(options.shard_index, options.shard_count) = parse_shard(shard);
  if (!resume.empty()) {
    options.out_dir = resume;
    options.resume = true;
  }
  if (options.resume && options.overwrite) throw ConfigError("--resume and --overwrite exclude each other");
  if (options.shard_count > 1)
    options.out_dir = (fs::path(options.out_dir) / ("shard-" + std::to_string(options.shard_index) + "-of-" +
                                                    std::to_string(options.shard_count))).string();
  PluginRegistry registry(PluginRegistry::default_search_dirs(g.plugin_paths));
  std::vector<Override> overrides;
  for (const auto& s : g.overrides) overrides.push_back(parse_override(s));
  PipelineConfig cfg = PipelineConfig::load(file, overrides, registry);
  Generator generator(cfg, registry);
  // Worker processes run this executable's `worker` command on the same config and plugin paths.
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    options.worker_command = {self.string()};
    for (const std::string& p : g.plugin_paths) {
      options.worker_command.push_back("--plugin-path");
      options.worker_command.push_back(fs::absolute(p).string());
    }
    options.worker_command.push_back("worker");
    options.worker_command.push_back(fs::absolute(file).string());
    for (const std::string& s : g.overrides) {
      options.worker_command.push_back("--set");
      options.worker_command.push_back(s);
    }
  }
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  auto progress = [&](const Progress& p) {
    const double rate = p.elapsed > 0 ? p.accepted / p.elapsed : 0.0;
    const double eta = rate > 0 ? (p.target - p.accepted) / rate : 0.0;
    if (tty) {
      const int width = 28, filled = p.target ? width * p.accepted / p.target : width;
      std::fprintf(stderr, "\r[%s%s] %d/%d accepted, %d rejected, %.2f episodes/s, ETA %.0fs   ",
                   std::string(static_cast<size_t>(filled), '#').c_str(),
                   std::string(static_cast<size_t>(width - filled), '.').c_str(), p.accepted, p.target, p.rejected,
                   rate, eta);
      std::fflush(stderr);
    } else {
      std::fprintf(stderr, "[%d/%d accepted, %d rejected, %.2f/s, ETA %.0fs] %s\n", p.accepted, p.target, p.rejected,
                   rate, eta, p.last.c_str());
    }
  };
  g_stop = false;
  options.stop = &g_stop;
  auto* previous = std::signal(SIGINT, on_interrupt);
  GenerationStats stats;
  try {
    stats = generator.run(options, progress);
  } catch (const RunError&) {
    std::signal(SIGINT, previous);
    if (tty) std::fprintf(stderr, "\n");
    std::ifstream md(fs::path(options.out_dir) / "stats.md");
    if (md) std::cout << md.rdbuf();
    throw;
  }
  std::signal(SIGINT, previous);
  if (tty) std::fprintf(stderr, "\n");
  if (stats.interrupted) {
    // The command that continues this run: the same settings, which --resume checks.
    const GenerateOptions defaults;
    std::ostringstream again;
    // --resume takes the directory given to --out; a shard's own directory is below it.
    const std::string base = options.shard_count > 1 ? fs::path(options.out_dir).parent_path().string() : options.out_dir;
    again << "densereward generate " << file << " --resume " << (resume.empty() ? base : resume);
    if (options.episodes_per_mode > 0) again << " --episodes-per-mode " << options.episodes_per_mode;
    else if (options.episodes != defaults.episodes) again << " --episodes " << options.episodes;
    if (options.seed != defaults.seed) again << " --seed " << options.seed;
    if (options.episodes_per_shard != defaults.episodes_per_shard) again << " --episodes-per-shard " << options.episodes_per_shard;
    if (options.max_attempts != defaults.max_attempts) again << " --max-attempts " << options.max_attempts;
    if (!options.previews) again << " --no-previews";
    if (!shard.empty()) again << " --shard " << shard;
    if (options.workers != defaults.workers) again << " --workers " << options.workers;
    for (size_t i = 0; i < options.modes.size(); ++i) again << (i ? "," : " --modes ") << options.modes[i];
    for (const auto& p : g.plugin_paths) again << " --plugin-path " << p;
    for (const auto& o : g.overrides) again << " --set '" << o << "'";
    std::cout << "interrupted: " << stats.accepted << " episodes committed to " << options.out_dir
              << "; the episodes in flight were finished or dropped. Continue with:\n  " << again.str() << "\n"
              << stats_markdown(stats);
    return 130;
  }
  std::cout << "wrote " << stats.accepted << " episodes (" << stats.frames << " frames) from " << stats.attempts
            << " attempts to " << options.out_dir << " in " << stats.wall_seconds << " s";
  if (stats.resumed_slots > 0) std::cout << " (" << stats.resumed_slots << " were already done)";
  std::cout << "\n" << stats_markdown(stats);
  return 0;
}

int merge(const GlobalOptions&, const std::vector<std::string>& shards, const std::string& out, bool overwrite) {
  const MergeSummary m = merge_shards(shards, out, overwrite);
  std::cout << "merged " << m.shards << " shards: " << m.episodes << " episodes (" << m.stats.frames << " frames) into "
            << out << "\n" << stats_markdown(m.stats);
  return 0;
}

int verify(const GlobalOptions&, const std::string& dir) {
  const VerifyReport r = verify_dataset(dir);
  std::cout << "| shards | episodes | ok | corrupt | missing | without checksum |\n|---|---|---|---|---|---|\n| " << r.shards
            << " | " << r.episodes << " | " << r.ok << " | " << r.corrupt.size() << " | " << r.missing.size() << " | "
            << r.unchecked << " |\n";
  for (const auto& p : r.corrupt) std::cout << "corrupt: " << p.where << ": " << p.what << "\n";
  for (const auto& p : r.missing) std::cout << "missing: " << p.where << ": " << p.what << "\n";
  const bool good = r.corrupt.empty() && r.missing.empty();
  std::cout << (good ? "verify: ok\n" : "verify: FAILED\n");
  return good ? 0 : 1;
}

int compare(const GlobalOptions&, const std::vector<std::string>& runs, const std::string& out) {
  const std::string text = compare_runs_markdown(runs);
  std::cout << text;
  if (!out.empty()) write_file_atomic(out, text);
  return 0;
}

int inspect(const GlobalOptions&, const std::string& dir) {
  std::vector<fs::path> shards;
  for (const std::string& f : shard_files(dir)) shards.push_back(f);
  const fs::path stats = fs::path(dir) / "stats.md";
  if (shards.empty() && !fs::exists(stats))
    throw ConfigError("'" + dir + "' is not a DenseReward dataset (no data_*.hdf5 and no stats.md)");
  if (fs::exists(stats)) {
    std::ifstream in(stats);
    std::cout << in.rdbuf() << "\n";
  }
  std::cout << "## Shards\n\n| file | episodes | frames |\n|---|---|---|\n";
  H5::Exception::dontPrint();
  for (const fs::path& p : shards) {
    try {
      H5::H5File f(p.string(), H5F_ACC_RDONLY);
      H5::Group data = f.openGroup("data");
      long frames = 0;
      const hsize_t n = data.getNumObjs();
      for (hsize_t i = 0; i < n; ++i) {
        H5::Group demo = data.openGroup(data.getObjnameByIdx(i));
        long long samples = 0;
        demo.openAttribute("num_samples").read(H5::PredType::NATIVE_INT64, &samples);
        frames += samples;
      }
      std::cout << "| " << p.filename().string() << " | " << n << " | " << frames << " |\n";
    } catch (const H5::Exception& e) {
      std::cout << "| " << p.filename().string() << " | unreadable: " << e.getDetailMsg() << " | |\n";
    }
  }
  return 0;
}

}  // namespace densereward::cli
