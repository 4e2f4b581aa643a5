// `densereward generate`, `worker`, `merge`, `verify`, `compare` and `inspect`.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "core/cli/commands.h"
#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/dataset/dataset_verify.h"
#include "core/dataset/hdf5_reader.h"
#include "core/pipeline/merge.h"
#include "core/pipeline/source_comparison.h"
#include "core/workflows/generate.h"
#include "core/workflows/label.h"

namespace fs = std::filesystem;

namespace densereward::cli {

namespace {

// The progress of a run: a bar on a terminal, one line per committed slot otherwise.
void print_progress(const Progress& p, bool tty) {
  const double rate = p.elapsed > 0 ? p.accepted / p.elapsed : 0.0;
  const double eta = rate > 0 ? (p.target - p.accepted) / rate : 0.0;
  if (tty) {
    const int width = 28, filled = p.target ? width * p.accepted / p.target : width;
    std::fprintf(stderr, "\r[%s%s] %d/%d accepted, %d rejected, %.2f episodes/s, ETA %.0fs   ",
                 std::string(static_cast<size_t>(filled), '#').c_str(),
                 std::string(static_cast<size_t>(width - filled), '.').c_str(), p.accepted, p.target, p.rejected, rate,
                 eta);
    std::fflush(stderr);
  } else {
    std::fprintf(stderr, "[%d/%d accepted, %d rejected, %.2f/s, ETA %.0fs] %s\n", p.accepted, p.target, p.rejected,
                 rate, eta, p.last.c_str());
  }
}

// The command that continues an interrupted run: the same settings, which --resume checks.
std::string resume_command(const Context& ctx, const GenerateRequest& r) {
  const GenerateOptions& o = r.options;
  const GenerateOptions defaults;
  std::ostringstream again;
  // --resume takes the directory given to --out; a shard's own directory is below it.
  const std::string base = o.shard_count > 1 ? fs::path(o.out_dir).parent_path().string() : o.out_dir;
  again << "densereward generate " << r.config << " --resume " << (r.resume.empty() ? base : r.resume);
  if (o.episodes_per_mode > 0) again << " --episodes-per-mode " << o.episodes_per_mode;
  else if (o.episodes != defaults.episodes) again << " --episodes " << o.episodes;
  if (o.seed != defaults.seed) again << " --seed " << o.seed;
  if (o.episodes_per_shard != defaults.episodes_per_shard) again << " --episodes-per-shard " << o.episodes_per_shard;
  if (o.max_attempts != defaults.max_attempts) again << " --max-attempts " << o.max_attempts;
  if (!o.previews) again << " --no-previews";
  if (!r.shard.empty()) again << " --shard " << r.shard;
  if (o.workers != defaults.workers) again << " --workers " << o.workers;
  for (size_t i = 0; i < o.modes.size(); ++i) again << (i ? "," : " --modes ") << o.modes[i];
  for (const auto& p : ctx.plugin_paths()) again << " --plugin-path " << p;
  for (const auto& s : ctx.override_texts()) again << " --set '" << s << "'";
  return again.str();
}

}  // namespace

int worker(Context& ctx, const std::string& file) { return serve_worker(ctx, file); }

int generate(Context& ctx, GenerateRequest& r) {
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  const InterruptScope interrupt;
  GenerationStats stats;
  try {
    stats = densereward::generate(ctx, r, [&](const Progress& p) { print_progress(p, tty); });
  } catch (const RunError&) {
    if (tty) std::fprintf(stderr, "\n");
    std::ifstream md(fs::path(r.options.out_dir) / "stats.md");
    if (md) std::cout << md.rdbuf();
    throw;
  }
  if (tty) std::fprintf(stderr, "\n");
  const GenerateOptions& options = r.options;
  if (stats.interrupted) {
    std::cout << "interrupted: " << stats.accepted << " episodes committed to " << options.out_dir
              << "; the episodes in flight were finished or dropped. Continue with:\n  " << resume_command(ctx, r)
              << "\n" << stats_markdown(stats);
    return 130;
  }
  std::cout << "wrote " << stats.accepted << " episodes (" << stats.frames << " frames) from " << stats.attempts
            << " attempts to " << options.out_dir << " in " << stats.wall_seconds << " s";
  if (stats.resumed_slots > 0) std::cout << " (" << stats.resumed_slots << " were already done)";
  std::cout << "\n" << stats_markdown(stats);
  return 0;
}

int merge(Context&, const std::vector<std::string>& shards, const std::string& out, bool overwrite) {
  const MergeSummary m = merge_shards(shards, out, overwrite);
  std::cout << "merged " << m.shards << " shards: " << m.episodes << " episodes (" << m.stats.frames << " frames) into "
            << out << "\n" << stats_markdown(m.stats);
  return 0;
}

int verify(Context&, const std::string& dir) {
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

int compare(Context&, const std::vector<std::string>& runs, const std::string& out) {
  const std::string text = compare_runs_markdown(runs);
  std::cout << text;
  if (!out.empty()) write_file_atomic(out, text);
  return 0;
}

int inspect(Context&, const std::string& dir) {
  const std::vector<ShardCount> shards = count_shards(dir);
  const fs::path stats = fs::path(dir) / "stats.md";
  if (shards.empty() && !fs::exists(stats))
    throw ConfigError("'" + dir + "' is not a DenseReward dataset (no data_*.hdf5 and no stats.md)");
  if (fs::exists(stats)) {
    std::ifstream in(stats);
    std::cout << in.rdbuf() << "\n";
  }
  std::cout << "## Shards\n\n| file | episodes | frames |\n|---|---|---|\n";
  int unreadable = 0;
  for (const ShardCount& c : shards) {
    const std::string name = fs::path(c.file).filename().string();
    if (c.unreadable.empty()) {
      std::cout << "| " << name << " | " << c.episodes << " | " << c.frames << " |\n";
    } else {
      std::cout << "| " << name << " | unreadable: " << c.unreadable << " | |\n";
      ++unreadable;
    }
  }
  if (unreadable == 0) return 0;
  std::cerr << "error: " << unreadable << " of " << shards.size() << " shards of '" << dir
            << "' cannot be read (`densereward verify` names the damaged episodes)\n";
  return 1;
}

int label(Context& ctx, const LabelRequest& request) {
  const LabelSummary s = label_demonstrations(ctx, request, [](const std::string& line) { std::cerr << line << "\n"; });
  std::cout << "labelled " << s.labelled << " demonstrations (" << s.frames << " frames) of " << request.demos << " into "
            << request.out << "; " << s.succeeded << " succeed by the tracker's outcome";
  if (s.failed > 0) std::cout << "; " << s.failed << " could not be labelled";
  if (!request.branch_modes.empty())
    std::cout << "; " << s.branches << " branches accepted of " << s.branch_attempts << " attempts";
  std::cout << " (" << s.report << ")\n";
  // Branches asked for and none accepted: the run's branching failed as a whole.
  return s.failed > 0 || (!request.branch_modes.empty() && s.branches == 0) ? 1 : 0;
}

}  // namespace densereward::cli
