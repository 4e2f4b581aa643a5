// The CLI's commands (core/cli/commands.h) called as main.cpp calls them: what they print, the
// exit codes they return, and the errors they leave to main.cpp's exit codes (ConfigError: 2).
#include "core/cli/commands.h"

#include <gtest/gtest.h>

#include <iostream>
#include <sstream>

#include "core/common/errors.h"
#include "core/workflows/mpc.h"

namespace densereward::cli {
namespace {

// Runs a command with std::cout captured.
template <class F>
std::pair<int, std::string> printed(F&& command) {
  std::ostringstream out;
  std::streambuf* saved = std::cout.rdbuf(out.rdbuf());
  int code = -1;
  try {
    code = command();
  } catch (...) {
    std::cout.rdbuf(saved);
    throw;
  }
  std::cout.rdbuf(saved);
  return {code, out.str()};
}

const std::string kConfigs = std::string(DR_SOURCE_DIR) + "/configs/";

TEST(Commands, ConfigCheckPrintsTheBlocksAndTheDigest) {
  Context ctx({DR_PLUGIN_DIR}, {});
  const auto [code, text] = printed([&] { return config_check(ctx, kConfigs + "default.yaml"); });
  EXPECT_EQ(code, 0);
  EXPECT_NE(text.find("default.yaml: ok (7 plugin blocks, digest "), std::string::npos) << text;
  Context bad({DR_PLUGIN_DIR}, {"episode.frame_hz=0"});
  EXPECT_THROW(printed([&] { return config_check(bad, kConfigs + "default.yaml"); }), ConfigError);
}

TEST(Commands, PluginsDescribePrintsEveryKeyWithItsDefaultAndRange) {
  Context ctx({DR_PLUGIN_DIR}, {});
  const auto [code, text] = printed([&] { return plugins_describe(ctx, "mountain"); });
  EXPECT_EQ(code, 0);
  EXPECT_NE(text.find("half_life: double in [0.01, 100], default 0.8"), std::string::npos) << text;
}

TEST(Commands, MpcWithoutAScorerIsAUsageError) {
  Context ctx({DR_PLUGIN_DIR}, {});
  MpcRequest r;
  r.config = kConfigs + "mpc.yaml";
  EXPECT_THROW(cli::mpc(ctx, r), ConfigError);
}

}  // namespace
}  // namespace densereward::cli
