// The mpc workflow (core/workflows/mpc.h) called as a front calls it: its files, its tables, its
// log, and the input it refuses before anything is written.
#include "core/workflows/mpc.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/common/errors.h"

namespace densereward {
namespace {

namespace fs = std::filesystem;

Context small_context() {
  return Context({DR_PLUGIN_DIR}, {"mpc.episodes=1", "mpc.steps=2", "mpc.tasks=[can]", "mpc.workers=1",
                                   "cameras.0.width=32", "cameras.0.height=32", "cameras.1.width=32",
                                   "cameras.1.height=32"});
}

TEST(MpcWorkflow, WritesItsTablesLogAndVideosAndReportsEachEpisode) {
  Context ctx = small_context();
  MpcRequest r;
  r.config = std::string(DR_SOURCE_DIR) + "/configs/mpc.yaml";
  r.scorers = {"ideal", "oracle_label"};
  r.out_dir = ::testing::TempDir() + "mpc_workflow";
  fs::remove_all(r.out_dir);
  std::vector<std::string> lines;
  const MpcReport report = mpc(ctx, r, [&](const std::string& line) { lines.push_back(line); });
  EXPECT_TRUE(report.unmeasured.empty());
  EXPECT_NE(report.markdown.find("| ideal |"), std::string::npos) << report.markdown;
  EXPECT_NE(report.markdown.find("| oracle_label |"), std::string::npos) << report.markdown;
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].rfind("ideal can episode 0: d_min ", 0), 0u) << lines[0];
  for (const char* f : {"mpc.md", "mpc.json", "mpc_log.csv", "videos/ideal_can_0.mp4", "videos/oracle_label_can_0.mp4"})
    EXPECT_TRUE(fs::exists(fs::path(r.out_dir) / f)) << f;
  std::ifstream in(fs::path(r.out_dir) / "mpc.json");
  const auto json = nlohmann::json::parse(in);
  EXPECT_EQ(json["mpc"]["steps"], 2) << "the options as the table writes them";
  EXPECT_EQ(json["rows"]["ideal"]["can"]["d_min"].size(), 1u);
  EXPECT_LE(json["rows"]["ideal"]["avg"].get<double>(), json["rows"]["oracle_label"]["avg"].get<double>() + 1e-9)
      << "ideal is the lower bound";
  std::ifstream csv(fs::path(r.out_dir) / "mpc_log.csv");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 1 + 2 * 2) << "a header, then a line per decision of each row";
}

TEST(MpcWorkflow, RefusesNoScorerAndAnUnknownCameraBeforeWriting) {
  Context ctx = small_context();
  MpcRequest r;
  r.config = std::string(DR_SOURCE_DIR) + "/configs/mpc.yaml";
  r.out_dir = ::testing::TempDir() + "mpc_workflow_refused";
  fs::remove_all(r.out_dir);
  EXPECT_THROW(mpc(ctx, r), ConfigError);
  EXPECT_FALSE(fs::exists(r.out_dir));
  Context other({DR_PLUGIN_DIR}, {"mpc.camera=nowhere", "mpc.episodes=1", "mpc.steps=1"});
  r.scorers = {"ideal"};
  try {
    (void)mpc(other, r);
    ADD_FAILURE() << "an unknown camera was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no camera named 'nowhere' in 'cameras' (mpc.camera)"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace densereward
