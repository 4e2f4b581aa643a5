#include "core/pipeline/source_comparison.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/common/errors.h"

namespace densereward {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Run {
  std::string column;  // the source, with the directory's name when two runs share a source
  json stats;
};

std::string percent(double num, double den) {
  if (den <= 0) return "–";
  std::ostringstream os;
  os.precision(3);
  os << 100.0 * num / den << "%";
  return os.str();
}

std::string number(double v, int precision = 3) {
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

}  // namespace

std::string compare_runs_markdown(const std::vector<std::string>& run_dirs) {
  if (run_dirs.empty()) throw ConfigError("compare: name at least one run directory");
  std::vector<Run> runs;
  std::map<std::string, int> per_source;
  for (const std::string& dir : run_dirs) {
    const fs::path file = fs::path(dir) / "stats.json";
    std::ifstream in(file);
    if (!in) throw ConfigError("'" + dir + "' has no stats.json: is it a run directory written by `generate`?");
    Run r;
    try {
      r.stats = json::parse(in);
      r.column = r.stats.at("source").get<std::string>();
      (void)r.stats.at("modes").items();
      (void)r.stats.at("episodes").get<long>();
      (void)r.stats.at("attempts").get<long>();
    } catch (const json::exception& e) {
      throw ConfigError("'" + file.string() + "' cannot be read: " + e.what());
    }
    ++per_source[r.column];
    runs.push_back(std::move(r));
  }
  for (size_t i = 0; i < runs.size(); ++i)
    if (per_source[runs[i].column] > 1)
      runs[i].column += " (" + fs::path(run_dirs[i]).lexically_normal().filename().string() + ")";

  std::set<std::string> modes;
  for (const Run& r : runs)
    for (const auto& [name, m] : r.stats.at("modes").items()) modes.insert(name);

  std::ostringstream os;
  os << "# Outcomes per source\n\nAccepted episodes / attempts (acceptance) per failure mode.\n\n| mode |";
  for (const Run& r : runs) os << " " << r.column << " |";
  os << "\n|---|";
  for (size_t i = 0; i < runs.size(); ++i) os << "---|";
  os << "\n";
  auto cell = [](const json& m) {
    const long acc = m.value("episodes", 0L), att = m.value("attempts", 0L);
    return std::to_string(acc) + "/" + std::to_string(att) + " (" + percent(static_cast<double>(acc), static_cast<double>(att)) + ")";
  };
  for (const std::string& mode : modes) {
    os << "| " << mode << " |";
    for (const Run& r : runs) {
      const json& ms = r.stats.at("modes");
      os << " " << (ms.contains(mode) ? cell(ms.at(mode)) : std::string("–")) << " |";
    }
    os << "\n";
  }
  os << "| **all** |";
  for (const Run& r : runs) os << " " << cell(r.stats) << " |";
  os << "\n\n# Throughput per mode and source\n\nAccepted episodes per second of pipeline work (every stage "
        "of every attempt of the mode, summed over workers; physics share in brackets).\n\n| mode |";
  for (const Run& r : runs) os << " " << r.column << " |";
  os << "\n|---|";
  for (size_t i = 0; i < runs.size(); ++i) os << "---|";
  os << "\n";
  for (const std::string& mode : modes) {
    os << "| " << mode << " |";
    for (const Run& r : runs) {
      const json& ms = r.stats.at("modes");
      const json m = ms.contains(mode) ? ms.at(mode) : json::object();
      const double sec = m.value("seconds", 0.0), phys = m.value("physics_seconds", 0.0);
      os << " " << (sec > 0 ? number(m.value("episodes", 0.0) / sec) + " (" + percent(phys, sec) + ")" : std::string("–"))
         << " |";
    }
    os << "\n";
  }
  os << "\n# Cost per source\n\n| |";
  for (const Run& r : runs) os << " " << r.column << " |";
  os << "\n|---|";
  for (size_t i = 0; i < runs.size(); ++i) os << "---|";
  os << "\n";
  auto row = [&](const std::string& label, auto value) {
    os << "| " << label << " |";
    for (const Run& r : runs) os << " " << value(r.stats) << " |";
    os << "\n";
  };
  row("frames", [](const json& s) { return std::to_string(s.value("frames", 0L)); });
  row("accepted episodes per second", [](const json& s) { return number(s.value("accepted_per_second", 0.0)); });
  row("physics seconds per attempt", [](const json& s) {
    const double att = s.value("attempts", 0.0);
    return att > 0 ? number(s.value("seconds", json::object()).value("physics", 0.0) / att) : std::string("–");
  });
  row("physics steps per second", [](const json& s) {
    const double t = s.value("seconds", json::object()).value("physics", 0.0);
    return t > 0 ? number(s.value("steps", 0.0) / t, 4) : std::string("–");
  });
  row("most common rejection", [](const json& s) {
    const auto [reason, n] = most_common_rejection(s);
    return n > 0 ? reason + " (" + std::to_string(n) + ")" : std::string("none");
  });
  return os.str();
}

std::pair<std::string, long> most_common_rejection(const nlohmann::json& stats) {
  std::pair<std::string, long> best{"", 0};
  const nlohmann::json rejections = stats.value("rejections", nlohmann::json::object());
  for (const auto& [reason, count] : rejections.items())
    if (count.get<long>() > best.second) best = {reason, count.get<long>()};
  return best;
}

}  // namespace densereward
