// `densereward compare`: one column per source from each run's stats.json; clear errors naming
// the run or the file that cannot be read.
#include "core/pipeline/source_comparison.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/common/errors.h"

namespace densereward {
namespace {

namespace fs = std::filesystem;

std::string run(const fs::path& dir, const std::string& stats_json) {
  fs::create_directories(dir);
  std::ofstream(dir / "stats.json") << stats_json;
  return dir.string();
}

std::string stats(const std::string& source, int ok, int attempts) {
  return R"({"source": ")" + source + R"(", "episodes": )" + std::to_string(ok) + R"(, "attempts": )" +
         std::to_string(attempts) + R"(, "frames": 100, "accepted_per_second": 0.5, "steps": 4000,
  "seconds": {"physics": 2.0}, "rejections": {"object not lifted": 1},
  "modes": {"success": {"episodes": )" + std::to_string(ok) + R"(, "attempts": )" + std::to_string(attempts) +
         R"(, "seconds": 4.0, "physics_seconds": 1.0}}})";
}

TEST(CompareRuns, OneColumnPerSourceWithRatesPerMode) {
  const fs::path tmp = fs::temp_directory_path() / "dr_compare_test";
  fs::remove_all(tmp);
  const std::string md = compare_runs_markdown(
      {run(tmp / "a", stats("mujoco", 2, 2)), run(tmp / "b", stats("bullet", 2, 4)), run(tmp / "c", stats("simbody", 1, 4))});
  EXPECT_NE(md.find("| mode | mujoco | bullet | simbody |"), std::string::npos) << md;
  EXPECT_NE(md.find("| success | 2/2 (100%) | 2/4 (50%) | 1/4 (25%) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| physics steps per second | 2000 | 2000 | 2000 |"), std::string::npos) << md;
  EXPECT_NE(md.find("object not lifted (1)"), std::string::npos) << md;
  // Two runs of one source are told apart by their directories.
  const std::string twice = compare_runs_markdown({run(tmp / "x", stats("bullet", 1, 1)), run(tmp / "y", stats("bullet", 1, 2))});
  EXPECT_NE(twice.find("| mode | bullet (x) | bullet (y) |"), std::string::npos) << twice;
  fs::remove_all(tmp);
}

TEST(CompareRuns, NamesTheRunOrFileItCannotRead) {
  const fs::path tmp = fs::temp_directory_path() / "dr_compare_bad";
  fs::remove_all(tmp);
  fs::create_directories(tmp / "empty");
  try {
    compare_runs_markdown({(tmp / "empty").string()});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("empty' has no stats.json"), std::string::npos) << e.what();
  }
  const std::string bad = run(tmp / "bad", R"({"source": "bullet", "modes": {}})");
  try {
    compare_runs_markdown({bad});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad/stats.json' cannot be read"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("episodes"), std::string::npos) << e.what();
  }
  fs::remove_all(tmp);
}

}  // namespace
}  // namespace densereward
