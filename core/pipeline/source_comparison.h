// Side-by-side statistics of runs from different simulator sources (the same config generated on
// MuJoCo, Bullet and Simbody): one column per source, a row per failure mode, read from each
// run's stats.json. `densereward compare` prints it.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <utility>
#include <vector>

namespace densereward {

// Markdown tables: accepted/attempts (acceptance) per mode and source, then frames, mean length,
// throughput, physics time and the most common rejection per source. Throws ConfigError naming
// the run directory or the stats.json key when a run cannot be read.
std::string compare_runs_markdown(const std::vector<std::string>& run_dirs);

// The commonest key of a stats.json's "rejections" and its count; {"", 0} when nothing was rejected.
std::pair<std::string, long> most_common_rejection(const nlohmann::json& stats);

}  // namespace densereward
