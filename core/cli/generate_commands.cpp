// `densereward generate` and `densereward inspect`.
#include <H5Cpp.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "core/cli/commands.h"
#include "core/config/pipeline_config.h"
#include "core/pipeline/generator.h"
#include "core/plugin_loader/plugin_registry.h"

namespace fs = std::filesystem;

namespace densereward::cli {

int generate(const GlobalOptions& g, const std::string& file, const GenerateOptions& options) {
  PluginRegistry registry(PluginRegistry::default_search_dirs(g.plugin_paths));
  std::vector<Override> overrides;
  for (const auto& s : g.overrides) overrides.push_back(parse_override(s));
  PipelineConfig cfg = PipelineConfig::load(file, overrides, registry);
  Generator generator(cfg, registry);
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
  GenerationStats stats;
  try {
    stats = generator.run(options, progress);
  } catch (const RunError&) {
    if (tty) std::fprintf(stderr, "\n");
    std::ifstream md(fs::path(options.out_dir) / "stats.md");
    if (md) std::cout << md.rdbuf();
    throw;
  }
  if (tty) std::fprintf(stderr, "\n");
  std::cout << "wrote " << stats.accepted << " episodes (" << stats.frames << " frames) from " << stats.attempts
            << " attempts to " << options.out_dir << " in " << stats.wall_seconds << " s\n"
            << stats_markdown(stats);
  return 0;
}

int inspect(const GlobalOptions&, const std::string& dir) {
  std::vector<fs::path> shards;
  std::error_code ec;
  if (fs::is_directory(dir, ec))
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().extension() == ".hdf5") shards.push_back(e.path());
  std::sort(shards.begin(), shards.end());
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
