// The densereward command line: exit codes and the messages a user sees.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

namespace {

struct CliRun {
  int code = -1;
  std::string output;  // stdout and stderr together
};

CliRun run(const std::string& args, const std::string& env = "") {
  const std::string cmd = env + (env.empty() ? "" : " ") + std::string(DR_CLI) + " " + args + " 2>&1";
  CliRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

const std::string kConfigs = std::string(DR_SOURCE_DIR) + "/configs/";
const std::string kFixtures = std::string(DR_FIXTURE_CONFIG_DIR) + "/";

TEST(Cli, VersionAndHelp) {
  CliRun v = run("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.output.find("plugin ABI 2.0"), std::string::npos) << v.output;
  CliRun h = run("--help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.output.find("plugins"), std::string::npos) << h.output;
  EXPECT_EQ(run("config check --help").code, 0);
  EXPECT_EQ(run("plugins describe --help").code, 0);
}

TEST(Cli, PluginsListShowsShippedPlugins) {
  CliRun r = run("plugins list");
  EXPECT_EQ(r.code, 0) << r.output;
  for (const char* name : {"monotonic", "mountain", "success", "time_linear", "random", "constant"})
    EXPECT_NE(r.output.find(name), std::string::npos) << name;
  EXPECT_NE(r.output.find("search path:"), std::string::npos);
}

TEST(Cli, PluginsListReportsBrokenLibraries) {
  CliRun r = run(std::string("plugins list --plugin-path ") + DR_FIXTURE_BROKEN_DIR);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("libraries that were not loaded:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("major versions differ"), std::string::npos) << r.output;
}

TEST(Cli, PluginsDescribe) {
  CliRun r = run("plugins describe mountain");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("half_life: double in [0.01, 100], default 0.8"), std::string::npos) << r.output;
  CliRun bad = run("plugins describe nosuch");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("no plugin named 'nosuch'"), std::string::npos) << bad.output;
}

TEST(Cli, ConfigCheckDefault) {
  CliRun r = run("config check " + kConfigs + "default.yaml");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find(": ok ("), std::string::npos) << r.output;
}

// A reward positive on every step (or chunk) with termination on success pays hovering short of
// the goal more than reaching it: `config check` says so, naming the keys; the config is still ok.
// Shaping weights and discounts outside [0, 1] and a scoring interval of 0 are refused.
TEST(Cli, ConfigCheckWarnsOfARewardThatPaysLingering) {
  const std::string check = "config check " + kConfigs + "rl.yaml ";
  for (const std::string reward : {"dense", "ppo"}) {
    CliRun r = run(check + "--set rl.reward=" + reward);
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("warning: rl.reward: " + reward + " pays a positive score on every"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("rl.terminate_on_success: true"), std::string::npos) << r.output;
  }
  for (const std::string sets : {"--set rl.reward=shaped", "--set rl.reward=dsrl", "--set rl.reward=sparse",
                                 "--set rl.reward=dense --set rl.terminate_on_success=false",
                                 "--set rl.reward=ppo --set rl.beta=0"}) {
    CliRun r = run(check + sets);
    EXPECT_EQ(r.code, 0) << sets << "\n" << r.output;
    EXPECT_EQ(r.output.find("warning: rl.reward"), std::string::npos) << sets << "\n" << r.output;
  }
  for (const std::string bad : {"rl.shaping_lambda=1.5", "rl.gamma=-0.1", "rl.gamma=1.01", "rl.score_every=0", "rl.chunk=0"}) {
    CliRun r = run(check + "--set " + bad);
    EXPECT_EQ(r.code, 2) << bad << "\n" << r.output;
    EXPECT_NE(r.output.find(bad.substr(0, bad.find('='))), std::string::npos) << bad << "\n" << r.output;
  }
}

// `config check` builds the world as `generate` does before its first attempt (the same code), so
// what generate would refuse at once is refused here, naming what to change.
TEST(Cli, ConfigCheckRunsTheChecksGenerateRuns) {
  const std::string check = "config check " + kConfigs + "default.yaml ";
  const auto refused = [&](const std::string& sets, const std::string& text) {
    CliRun r = run(check + sets);
    EXPECT_EQ(r.code, 2) << sets << "\n" << r.output;
    EXPECT_NE(r.output.find(text), std::string::npos) << sets << "\n" << r.output;
  };
  refused("--set 'robot.finger_joints=[]'", "robot.finger_joints is empty: episodes grasp with a parallel gripper");
  refused("--set 'robot.finger_joints=[nope]'", "has no joint 'nope'");
  refused("--set 'robot.home=[0, 0]'", "robot.home has 2 values");
  refused("--set 'scene.objects=[no_such_object]'", "no_such_object");
  const std::string robots = std::string(DR_SOURCE_DIR) + "/tests/fixtures/robots/";
  refused("--set robot.urdf=" + robots + "world_link.urdf --set robot.ee_link=tip --set 'robot.home=[0.1]' "
          "--set 'robot.finger_joints=[jf]'",
          "has a link named 'world', a name the simulation gives its world body");
  refused("--set robot.urdf=" + robots + "mjcf_arm.xml", "is an MJCF (MuJoCo XML) model, not a URDF");
  // The default config copied elsewhere: its relative asset paths no longer resolve.
  const std::string copy = ::testing::TempDir() + "copied_config";
  std::filesystem::create_directories(copy);
  std::filesystem::copy_file(kConfigs + "default.yaml", copy + "/default.yaml",
                             std::filesystem::copy_options::overwrite_existing);
  CliRun moved = run("config check " + copy + "/default.yaml");
  EXPECT_EQ(moved.code, 2) << moved.output;
  EXPECT_NE(moved.output.find(copy + "/default.yaml: scene.object_library (its default): 'objects/library.yaml' "
                              "(relative to the config's folder, " + copy + ") does not exist; the shipped one is " +
                              std::string(DR_SOURCE_DIR) + "/configs/objects/library.yaml"),
            std::string::npos) << moved.output;
  // Given in the file: named with its line, and where the shipped robots are.
  std::ofstream(copy + "/robot.yaml") << "schema_version: 1\nscene: { object_library: " << kConfigs
                                      << "objects/library.yaml }\nrobot:\n  urdf: robots/panda.urdf\n";
  CliRun robot = run("config check " + copy + "/robot.yaml");
  EXPECT_EQ(robot.code, 2) << robot.output;
  EXPECT_NE(robot.output.find(copy + "/robot.yaml:4:9: robot.urdf: 'robots/panda.urdf'"), std::string::npos)
      << robot.output;
  EXPECT_NE(robot.output.find("the shipped one is " + std::string(DR_SOURCE_DIR) + "/configs/robots/panda.urdf"),
            std::string::npos) << robot.output;
}

// A world the engine refuses whatever the seed (here a renderer that builds none): the run stops
// after kSameBuildErrorSeeds attempts with the engine's message, instead of spending every attempt
// of every slot on it.
TEST(Cli, AWorldTheEngineRefusesOnEverySeedStopsTheRunAtOnce) {
  const std::string out = ::testing::TempDir() + "cli_unbuildable";
  std::filesystem::remove_all(out);
  CliRun r = run("--plugin-path " + std::string(DR_FIXTURE_FAULTS_DIR) + " generate " + kConfigs +
                 "all_modes.yaml --set renderer.plugin=unbuildable --episodes 4 --workers 1 --no-previews --out " + out);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("the world was refused on 3 seeds in a row with the same error: renderer build failed: "
                          "fixture: this renderer builds no world; no seed changes that, so the run is stopped"),
            std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("given up after"), std::string::npos) << r.output;
}

// A failure mode's hook ends an attempt with EpisodeContext::reject: the reason is counted like the
// runner's own; an empty reason is named as the mode's mistake, with the hook.
TEST(Cli, AHookEndsAnAttemptWithItsReason) {
  for (const std::string fault : {"reject", "reject_empty"}) {
    const std::string out = ::testing::TempDir() + "cli_" + fault;
    std::filesystem::remove_all(out);
    CliRun r = run("--plugin-path " + std::string(DR_FIXTURE_FAULTS_DIR) + " generate " + kConfigs +
                   "default.yaml --set 'modes=[{plugin: fault, fault: " + fault + "}]' --episodes 1 --max-attempts 2 "
                   "--workers 1 --no-previews --out " + out);
    EXPECT_EQ(r.code, 1) << r.output;  // every attempt ended: nothing was made
    std::ifstream in(out + "/stats.json");
    const auto stats = nlohmann::json::parse(in);
    const std::string text = stats.dump();
    if (fault == "reject") {
      EXPECT_NE(text.find("\"fault fixture: ended during the lift\""), std::string::npos) << text;
    } else {
      EXPECT_NE(text.find("a failure mode ended an attempt without a reason"), std::string::npos) << text;
      EXPECT_NE(text.find("failure mode 'fault' called EpisodeContext::reject(\\\"\\\") in on_control"), std::string::npos)
          << text;
    }
  }
}

TEST(Cli, MisspelledKeyGivesFileLineAndValidKeys) {
  CliRun r = run("config check " + kFixtures + "misspelled.yaml");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("misspelled.yaml:5:32: unknown key 'half_lfe'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("valid keys: plugin, library, name, half_life, floor, max_peak"),
            std::string::npos) << r.output;
}

TEST(Cli, SyntaxErrorAndMissingFile) {
  CliRun s = run("config check " + kFixtures + "bad_syntax.yaml");
  EXPECT_EQ(s.code, 2);
  EXPECT_NE(s.output.find("bad_syntax.yaml:5:"), std::string::npos) << s.output;
  EXPECT_NE(s.output.find("YAML syntax error"), std::string::npos) << s.output;
  CliRun m = run("config check /no/such.yaml");
  EXPECT_EQ(m.code, 2);
  EXPECT_NE(m.output.find("/no/such.yaml: config file does not exist"), std::string::npos) << m.output;
}

TEST(Cli, BrokenPluginThroughConfig) {
  CliRun r = run("config check " + kFixtures + "broken_plugin.yaml --plugin-path " + DR_FIXTURE_BROKEN_DIR);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("broken_plugin.yaml:5:48:"), std::string::npos) << r.output;  // its library: value
  EXPECT_NE(r.output.find("major versions differ"), std::string::npos) << r.output;
}

TEST(Cli, SetOverridesAndShow) {
  CliRun r = run("config show " + kConfigs + "default.yaml --set modes.0.curve.exponent=2");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("exponent: 2"), std::string::npos) << r.output;
  CliRun bad = run("config check " + kConfigs + "default.yaml --set modes.0.curve.exponent=99");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("--set modes.0.curve.exponent=99: bad value for 'exponent'"),
            std::string::npos) << bad.output;
  CliRun malformed = run("config check " + kConfigs + "default.yaml --set nothing");
  EXPECT_EQ(malformed.code, 2);
  EXPECT_NE(malformed.output.find("expected KEY=VALUE"), std::string::npos) << malformed.output;
}

// Configs that would quietly do something else are refused, naming the key (or the --set).
TEST(Cli, ConfigsThatWouldQuietlyDoSomethingElseAreRefused) {
  const std::string dir = ::testing::TempDir() + "quiet_configs/";
  std::filesystem::create_directories(dir);
  {
    std::ofstream quoted(dir + "quoted.yaml");
    std::ifstream in(kConfigs + "default.yaml");
    std::string line;
    while (std::getline(in, line)) {
      const auto at = line.find("frame_hz: 20");
      if (at != std::string::npos) line.replace(at, 12, "frame_hz: \"20\"");
      quoted << line << "\n";
    }
  }
  struct Case {
    std::string args, expected;
  } cases[] = {
      {"config check " + kConfigs + "default.yaml --set physics.control_hz=1", "episode.frame_hz (20) must divide physics.control_hz (1)"},
      {"config check " + kConfigs + "default.yaml --set episode.frame_hz=30", "episode.frame_hz (30) must divide physics.control_hz (100)"},
      {"config check " + kConfigs + "all_modes.yaml --set modes.0.weight=.inf", "modes.0.weight=.inf"},
      {"config check " + kConfigs + "default.yaml --set cameras.0.up=[0,0,0]", ".up: [0, 0, 0] is no direction"},
      {"config check " + dir + "quoted.yaml", "the string \"20\" (a number or a flag is written without quotes)"},
      {"config check " + kConfigs + "default.yaml --set physics.library=/etc/passwd", "--set physics.library=/etc/passwd: "},
      {"generate " + kConfigs + "default.yaml --episodes-per-mode 0 --out " + dir + "none", "--episodes-per-mode"},
  };
  for (const Case& c : cases) {
    const CliRun r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expected), std::string::npos) << c.args << "\n" << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "none")) << "a refused generate made its output folder";
}

TEST(Cli, UsageErrors) {
  CliRun a = run("frobnicate");
  EXPECT_EQ(a.code, 2);
  EXPECT_NE(a.output.find("unknown command 'frobnicate'"), std::string::npos) << a.output;
  CliRun b = run("plugins lst");
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.output.find("expected one of: list, describe"), std::string::npos) << b.output;
  EXPECT_EQ(run("plugins list --no-such-flag").code, 2);
  EXPECT_EQ(run("config check").code, 2);
  EXPECT_EQ(run("").code, 2);
}

}  // namespace

// ---- scene render ----------------------------------------------------------------------------

namespace {

TEST(CliSceneRender, WritesEveryCameraAndPrintsTheInstruction) {
  const std::string out = ::testing::TempDir() + "scene_render_test";
  std::filesystem::remove_all(out);
  CliRun r = run("scene render " + kConfigs + "default.yaml --seed 1 --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("instruction: "), std::string::npos) << r.output;
  for (const char* cam : {"exterior", "wrist"}) {
    const cv::Mat rgb = cv::imread(out + "/" + cam + "_rgb.png", cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(rgb.empty()) << cam;
    EXPECT_EQ(rgb.cols, 224);
    EXPECT_EQ(rgb.type(), CV_8UC3);
    cv::Scalar mean, stddev;
    cv::meanStdDev(rgb, mean, stddev);
    EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 20.0) << cam << " looks blank";
    const cv::Mat depth = cv::imread(out + "/" + cam + "_depth.png", cv::IMREAD_UNCHANGED);
    ASSERT_EQ(depth.type(), CV_16UC1) << cam;
    double lo = 0, hi = 0;
    cv::minMaxLoc(depth, &lo, &hi);
    EXPECT_GT(lo, 10.0) << cam;  // millimetres: nothing touches the lens
    EXPECT_LT(lo, hi);
  }
  EXPECT_TRUE(std::filesystem::exists(out + "/scene.json"));
  // The same seed renders the same bytes.
  const std::string out2 = out + "_again";
  ASSERT_EQ(run("scene render " + kConfigs + "default.yaml --seed 1 --out " + out2).code, 0);
  const cv::Mat a = cv::imread(out + "/exterior_rgb.png"), b = cv::imread(out2 + "/exterior_rgb.png");
  EXPECT_EQ(cv::norm(a, b, cv::NORM_L1), 0.0);
}

TEST(CliSceneRender, BadInputsAreClearErrors) {
  const std::string out = ::testing::TempDir() + "scene_render_bad";
  CliRun unknown = run("scene render " + kConfigs + "default.yaml --out " + out + " --set 'scene.objects=[can, unicorn]'");
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.output.find("scene.objects: no object named 'unicorn'"), std::string::npos) << unknown.output;
  CliRun crowded = run("scene render " + kConfigs + "default.yaml --out " + out +
                       " --set 'scene.workspace_x=[0.5, 0.51]' --set 'scene.workspace_y=[0, 0.01]' --set scene.placement_tries=3");
  EXPECT_EQ(crowded.code, 2);
  EXPECT_NE(crowded.output.find("(scene.placement_tries)"), std::string::npos) << crowded.output;
  CliRun robot = run("scene render " + kConfigs + "default.yaml --out " + out + " --set robot.ee_link=nothing");
  EXPECT_EQ(robot.code, 2);
  EXPECT_NE(robot.output.find("has no link 'nothing' (robot.ee_link)"), std::string::npos) << robot.output;
  // No EGL driver: glvnd finds no vendor library.
  CliRun gl = run("scene render " + kConfigs + "default.yaml --out " + out,
                  "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json");
  EXPECT_EQ(gl.code, 1);
  EXPECT_NE(gl.output.find("cannot create a headless OpenGL context"), std::string::npos) << gl.output;
}

// `densereward mpc` writes its table twice: mpc.md for people, mpc.json for scripts (the steer
// experiment's summary reads it), with the run seed that names the scenes.
TEST(CliMpc, WritesTheTableAndItsJsonWithTheRunSeed) {
  const std::string out = ::testing::TempDir() + "cli_mpc";
  std::filesystem::remove_all(out);
  CliRun r = run("mpc " + kConfigs + "mpc.yaml --scorer ideal --no-videos --out " + out +
                 " --set mpc.episodes=1 --set mpc.steps=2 --set 'mpc.tasks=[can]' --set mpc.seed=7");
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream f(out + "/mpc.json");
  ASSERT_TRUE(f.good());
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_EQ(j.at("seed").get<int>(), 7);
  EXPECT_EQ(j.at("episodes").get<int>(), 1);
  EXPECT_EQ(j.at("steps").get<int>(), 2);
  const nlohmann::json& can = j.at("rows").at("ideal").at("can");
  ASSERT_EQ(can.at("d_min").size(), 1u);
  const double d_min = can.at("d_min")[0].get<double>();
  EXPECT_GT(d_min, 0.0);
  EXPECT_LT(d_min, 1.0);
  EXPECT_DOUBLE_EQ(can.at("mean").get<double>(), d_min);
  EXPECT_TRUE(can.at("sd").is_null()) << "one episode has no spread";
  EXPECT_TRUE(j.at("rows").at("ideal").at("avg_se_scenes").is_null())
      << "nor one scene a standard error";
  EXPECT_GT(j.at("ms_per_decision").at("without_scorer").get<double>(), 0.0);
  std::ifstream md(out + "/mpc.md");
  const std::string table((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(table.find("| ideal | "), std::string::npos) << table;
  EXPECT_NE(table.find(" | 100.0% |"), std::string::npos) << "every candidate scored: " << table;
  EXPECT_DOUBLE_EQ(j.at("rows").at("ideal").at("candidates_scored").get<double>(), 1.0);
  // The true distance orders the candidates much as their labels do (not exactly: the label is
  // the phase-aware progress, not the distance).
  const double rank = j.at("rows").at("ideal").at("mean_rank_correlation").get<double>();
  EXPECT_GT(rank, 0.5);
  EXPECT_LE(rank, 1.0);
}

// Episode k of every task starts from scene k, so the Avg's uncertainty is over the scenes: the
// standard error of the scenes' averages over the tasks (not of the episodes taken one by one).
TEST(CliMpc, TheAverageCarriesItsStandardErrorOverTheScenes) {
  const std::string out = ::testing::TempDir() + "cli_mpc_scenes";
  std::filesystem::remove_all(out);
  CliRun r = run("mpc " + kConfigs + "mpc.yaml --scorer ideal --no-videos --out " + out +
                 " --set mpc.episodes=2 --set mpc.steps=1 --set 'mpc.tasks=[can, cup]'");
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream f(out + "/mpc.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  const nlohmann::json& row = j.at("rows").at("ideal");
  const auto can = row.at("can").at("d_min").get<std::vector<double>>();
  const auto cup = row.at("cup").at("d_min").get<std::vector<double>>();
  ASSERT_EQ(can.size(), 2u);
  ASSERT_EQ(cup.size(), 2u);
  const double scene0 = (can[0] + cup[0]) / 2, scene1 = (can[1] + cup[1]) / 2;
  EXPECT_NEAR(row.at("avg").get<double>(), (scene0 + scene1) / 2, 1e-12);
  // Two scenes: sd |a - b| / sqrt 2, over sqrt 2.
  EXPECT_NEAR(row.at("avg_se_scenes").get<double>(), std::abs(scene0 - scene1) / 2, 1e-12);
  EXPECT_GT(std::abs(scene0 - scene1), 1e-4) << "the two scenes start apart: " << j.dump();
  std::ifstream md(out + "/mpc.md");
  const std::string table((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(table.find("Avg +- its standard error over the 2 scenes"), std::string::npos) << table;
  // The scenes one by one: their seeds, and each row's average over the tasks.
  const auto seeds = j.at("scene_seeds").get<std::vector<std::uint64_t>>();
  ASSERT_EQ(seeds.size(), 2u);
  EXPECT_NE(seeds[0], seeds[1]);
  const auto scenes = row.at("scenes").get<std::vector<double>>();
  ASSERT_EQ(scenes.size(), 2u);
  EXPECT_NEAR(scenes[0], scene0, 1e-12);
  EXPECT_NEAR(scenes[1], scene1, 1e-12);
  char line[128];
  std::snprintf(line, sizeof line, "| 1 | %llu | %.3f |", static_cast<unsigned long long>(seeds[1]),
                scene1);
  EXPECT_NE(table.find(line), std::string::npos) << line << " in " << table;
}

// A scorer that fails on every candidate steered nothing: its row says n/a (not the start
// distance as a d_min), the run names the scorer and its reason, and exits non-zero.
TEST(CliMpc, AScorerThatScoredNothingIsNotAMeasurement) {
  const std::string out = ::testing::TempDir() + "cli_mpc_failing";
  std::filesystem::remove_all(out);
  CliRun r = run("--plugin-path " + std::string(DR_FIXTURE_SCORER_DIR) + " mpc " + kConfigs +
                 "mpc.yaml --scorer flaky --scorer ideal --no-videos --out " + out +
                 " --set mpc.episodes=1 --set mpc.steps=2 --set 'mpc.tasks=[can]' --set scorer.every_frame=true");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("error: scorer 'flaky' scored none of the 28 candidates (first reason: fixture: every frame)"),
            std::string::npos) << r.output;
  std::ifstream md(out + "/mpc.md");
  const std::string table((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(table.find("| flaky | n/a | n/a | n/a | n/a | 0.0% |"), std::string::npos) << table;
  std::ifstream f(out + "/mpc.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_TRUE(j.at("rows").at("flaky").at("can").at("mean").is_null()) << j.dump();
  EXPECT_TRUE(j.at("rows").at("flaky").at("avg").is_null());
  EXPECT_TRUE(j.at("rows").at("flaky").at("scenes").empty())
      << "no scene of it was measured either";
  const std::string scene0 =
      "| 0 | " + std::to_string(j.at("scene_seeds").at(0).get<std::uint64_t>()) + " | n/a | ";
  EXPECT_NE(table.find(scene0), std::string::npos) << scene0 << " in " << table;
  EXPECT_FALSE(j.at("rows").at("ideal").at("avg").is_null()) << "the other rows are still measured";
}

// `explain` over a recording of MPC's candidates: every group's rank correlation (oracle_label
// orders its candidates as their labels do: 1), a scorer's maps of a group, honest n/a where the
// scores cannot order anything, and bad input refused before anything is written.
TEST(CliExplain, RankCorrelationsMapsAndBadInput) {
  const std::string dir = ::testing::TempDir() + "cli_explain";
  std::filesystem::remove_all(dir);
  const std::string groups = dir + "/groups.h5";
  CliRun r = run("mpc " + kConfigs + "mpc.yaml --scorer oracle_label --no-videos --out " + dir + "/mpc" +
                 " --set mpc.episodes=1 --set mpc.steps=2 --set 'mpc.tasks=[can]' --set mpc.workers=1" +
                 " --set mpc.record_size=32 --set 'mpc.record_cameras=[exterior]' --set mpc.record_history=0" +
                 " --record-groups " + groups);
  ASSERT_EQ(r.code, 0) << r.output;

  {  // the mpc run's own figure: oracle_label orders every step's candidates as their labels do
    std::ifstream f(dir + "/mpc/mpc.json");
    EXPECT_EQ(nlohmann::json::parse(f).at("rows").at("oracle_label").at("mean_rank_correlation").get<double>(), 1.0);
    std::ifstream log(dir + "/mpc/mpc_log.csv");
    std::string header, first;
    std::getline(log, header);
    std::getline(log, first);
    EXPECT_EQ(header.substr(header.rfind(',') + 1), "rank_correlation");
    EXPECT_EQ(first.substr(first.rfind(',') + 1), "1.000") << first;
  }
  r = run("explain " + groups + " --out " + dir + "/list");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("| oracle_label | can | 0 | "), std::string::npos) << r.output;
  std::ifstream csv(dir + "/list/groups.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.substr(line.rfind(',') + 1), "rank_correlation");
  int rows = 0;
  while (std::getline(csv, line)) {
    EXPECT_EQ(line.substr(line.rfind(',') + 1), "1.000") << line;
    ++rows;
  }
  EXPECT_EQ(rows, 2);

  // The flaky fixture scores every candidate of a step alike (0.5): nothing to order, nothing hidden
  // changes it.
  const std::string fixtures = "--plugin-path " + std::string(DR_FIXTURE_SCORER_DIR) + " ";
  r = run(fixtures + "explain " + groups + " --group 1 --scorer flaky --patch 8 --stride 8 --out " + dir + "/maps");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("flaky's scores now n/a"), std::string::npos) << r.output;
  std::ifstream jf(dir + "/maps/group_1.json");
  const nlohmann::json j = nlohmann::json::parse(jf);
  EXPECT_TRUE(j.at("rank_correlation").is_null());
  EXPECT_EQ(j.at("rank_correlation_recorded").get<double>(), 1.0);
  ASSERT_EQ(j.at("candidates").size(), 28u);
  EXPECT_EQ(j.at("candidates")[0].at("score").get<double>(), 0.5);
  ASSERT_FALSE(j.at("maps").empty());
  for (const auto& m : j.at("maps")) {
    EXPECT_EQ(m.at("camera").get<std::string>(), "exterior");
    EXPECT_EQ(m.at("base").get<double>(), 0.5);
    // The recording placed the can in the frame; no patch on it changes flaky's score: no rank.
    const auto& can = m.at("object_region");
    ASSERT_FALSE(can.is_null()) << m.dump();
    EXPECT_TRUE(can.at("x").get<double>() >= 0 && can.at("x").get<double>() < 32) << can.dump();
    EXPECT_GT(can.at("patches").get<int>(), 0) << can.dump();
    EXPECT_TRUE(can.at("best_rank").is_null() && can.at("positive_share").is_null()) << can.dump();
    EXPECT_FALSE(m.at("container_region").is_null()) << m.dump();
    EXPECT_EQ(m.at("drop").size(), 16u);  // 4 x 4 patches of 8 px over 32 px
    for (const auto& d : m.at("drop")) EXPECT_EQ(d.get<double>(), 0.0);
  }
  const cv::Mat png = cv::imread(dir + "/maps/group_1.png", cv::IMREAD_COLOR);
  EXPECT_FALSE(png.empty());
  {
    std::ifstream md(dir + "/maps/explain.md");
    const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("| exterior | no patch on it lowers the score, n/a of the drop | no patch on it lowers the score"),
              std::string::npos) << text;
  }

  // A scorer that scores none of them fails the run, keeping the listing it wrote.
  r = run(fixtures + "explain " + groups + " --group 0 --scorer flaky --set scorer.every_frame=true --out " + dir +
          "/failing");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("scorer 'flaky' scored none of group 0's 28 candidates (first reason: fixture: every frame)"),
            std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir + "/failing/groups.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/failing/explain.md"));

  // Bad input: nothing is written.
  struct Bad {
    std::string args, says;
  };
  const std::vector<Bad> bad = {
      {groups + " --group 2 --scorer flaky", "--group 2: '" + groups + "' holds groups 0..1 (2)"},
      {groups + " --group 0", "--group needs --scorer"},
      {groups + " --scorer flaky", "--scorer needs --group"},
      {groups + " --group 0 --scorer oracle", "scorer 'oracle' reads no images"},
      {groups + " --group 0 --scorer flaky --patch 40", "occlusion patch 40 px does not fit frames of 32 px"},
      {kConfigs + "mpc.yaml", "is not a candidate-group file"},
  };
  for (const Bad& b : bad) {
    r = run(fixtures + "explain " + b.args + " --out " + dir + "/bad");
    EXPECT_EQ(r.code, 2) << b.args << ": " << r.output;
    EXPECT_NE(r.output.find(b.says), std::string::npos) << b.args << ": " << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir + "/bad")) << b.args;
  }
}

}  // namespace
