// Generator: the `generate` job. Creates the configured plugins once, runs episodes until the
// requested number is accepted (mixing modes by weight, retrying rejected attempts with new
// seeds), and writes HDF5 shards, previews and statistics.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/config/pipeline_config.h"
#include "core/pipeline/episode_runner.h"
#include "core/plugin_loader/plugin_registry.h"

namespace densereward {

struct GenerateOptions {
  int episodes = 10;        // accepted episodes in all, split over the modes by weight
  int episodes_per_mode = 0; // when > 0: this many accepted episodes of every mode instead
  std::uint64_t seed = 1;
  std::string out_dir = "out";
  int episodes_per_shard = 50;
  bool previews = true;
  int max_attempts = 0;  // per mode; 0: 5 x its target + 20
};

struct ModeStats {
  int target = 0, accepted = 0, attempts = 0;
  std::string stopped;  // why the mode was stopped before its target, empty otherwise
  long frames = 0;
  std::map<std::string, int> rejections;
};

struct GenerationStats {
  std::string source;
  int accepted = 0, attempts = 0;
  long frames = 0;
  double wall_seconds = 0;
  double writing_seconds = 0;  // HDF5 and previews, on the writer thread
  std::map<std::string, ModeStats> modes;  // by mode name
  std::map<std::string, int> rejections;   // by reason, all modes
  StageTimes times;                        // summed over attempts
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

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// stats.json and stats.md text.
std::string stats_json(const GenerationStats& s);
std::string stats_markdown(const GenerationStats& s);

}  // namespace densereward
