// Pipeline YAML: good configs, every kind of bad one (with file:line), overrides, defaults.
#include "core/config/pipeline_config.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/episode/episode_options.h"

namespace densereward {
namespace {

class PipelineConfigTest : public ::testing::Test {
 protected:
  PipelineConfigTest() : registry_({DR_PLUGIN_DIR}) {}

  PipelineConfig parse(const std::string& text, const std::vector<std::string>& sets = {}) {
    std::vector<Override> o;
    for (const auto& s : sets) o.push_back(parse_override(s));
    return PipelineConfig::parse(text, "test.yaml", "/cfg", o, registry_);
  }
  std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
    try {
      parse(text, sets);
    } catch (const ConfigError& e) {
      return e.what();
    }
    ADD_FAILURE() << "expected a ConfigError for:\n" << text;
    return "";
  }
  PluginRegistry registry_;
};

const char* const kGood =
    "schema_version: 1\n"
    "modes:\n"
    "  - plugin: success\n"
    "    weight: 3\n"
    "    curve: { plugin: mountain, half_life: 1.5 }\n"
    "scorer: { plugin: constant, value: 0.2 }\n";

TEST_F(PipelineConfigTest, GoodConfigResolvesPluginsAndFillsDefaults) {
  PipelineConfig cfg = parse(kGood);
  const auto& modes = cfg.slot_list("modes");
  ASSERT_EQ(modes.size(), 1u);
  EXPECT_EQ(modes[0].plugin, "success");
  EXPECT_DOUBLE_EQ(modes[0].extras.get_double("weight"), 3.0);
  EXPECT_DOUBLE_EQ(modes[0].params.get_double("min_lift_height"), 0.05);  // default
  const ConfigBlock* curve = modes[0].child("curve");
  ASSERT_NE(curve, nullptr);
  EXPECT_EQ(curve->slot, "modes[0].curve");
  EXPECT_DOUBLE_EQ(curve->params.get_double("half_life"), 1.5);
  EXPECT_DOUBLE_EQ(curve->params.get_double("floor"), 0.0);  // default
  EXPECT_EQ(curve->params.base_dir, "/cfg");
  ASSERT_NE(cfg.slot("scorer"), nullptr);
  EXPECT_DOUBLE_EQ(cfg.slot("scorer")->params.get_double("value"), 0.2);
  EXPECT_EQ(cfg.slot("physics"), nullptr);
  EXPECT_EQ(cfg.plugin_blocks().size(), 3u);
}

TEST_F(PipelineConfigTest, EffectiveConfigShowsEveryDefault) {
  const std::string y = parse(kGood).effective_yaml();
  EXPECT_NE(y.find("half_life: 1.5"), std::string::npos) << y;
  EXPECT_NE(y.find("max_peak: 0.95"), std::string::npos) << y;
  EXPECT_NE(y.find("min_lift_height: 0.05"), std::string::npos) << y;
  // The effective config is itself a valid config that gives the same digest.
  EXPECT_EQ(parse(y).digest(), parse(kGood).digest());
}

TEST_F(PipelineConfigTest, DigestFollowsValues) {
  EXPECT_EQ(parse(kGood).digest(), parse(kGood).digest());
  EXPECT_NE(parse(kGood).digest(), parse(kGood, {"modes.0.curve.half_life=2"}).digest());
  EXPECT_EQ(parse(kGood).digest().size(), 16u);
}

TEST_F(PipelineConfigTest, ShorthandPluginName) {
  PipelineConfig cfg = parse("schema_version: 1\nscorer: time_linear\n");
  EXPECT_EQ(cfg.slot("scorer")->plugin, "time_linear");
}

TEST_F(PipelineConfigTest, MisspelledKeyNamesFileLineAndValidKeys) {
  const std::string msg = error_of(
      "schema_version: 1\n"
      "modes:\n"
      "  - plugin: success\n"
      "    curve:\n"
      "      plugin: mountain\n"
      "      half_lfe: 2\n");
  EXPECT_EQ(msg.rfind("test.yaml:6:7: unknown key 'half_lfe' in 'modes[0].curve' (plugin 'mountain') "
                      "(did you mean 'half_life'?); valid keys: plugin, library, name, half_life, floor, "
                      "max_peak", 0), 0u) << msg;
}

TEST_F(PipelineConfigTest, WrongTypeNamesExpectedType) {
  const std::string msg = error_of("schema_version: 1\nscorer: { plugin: constant, value: high }\n");
  EXPECT_EQ(msg, "test.yaml:2:36: bad value for 'value' of plugin 'constant': expected double in "
                 "[0, 1], got 'high'");
}

TEST_F(PipelineConfigTest, OutOfRangeNamesRange) {
  const std::string msg = error_of("schema_version: 1\nscorer:\n  plugin: constant\n  value: 1.5\n");
  EXPECT_EQ(msg.rfind("test.yaml:4:10: bad value for 'value' of plugin 'constant': expected double in [0, 1], got '1.5'", 0), 0u) << msg;
}

TEST_F(PipelineConfigTest, NegativeWeightRefused) {
  const std::string msg = error_of("schema_version: 1\nmodes:\n  - { plugin: success, weight: -1 }\n");
  EXPECT_NE(msg.find("test.yaml:3:32: bad value for 'weight' of 'modes[0]': expected double >= 0"), std::string::npos) << msg;
}

TEST_F(PipelineConfigTest, UnknownSectionSuggests) {
  const std::string msg = error_of("schema_version: 1\nphyics: { plugin: mujoco }\n");
  EXPECT_EQ(msg.rfind("test.yaml:2:1: unknown section 'phyics' (did you mean 'physics'?); valid sections: "
                      "schema_version, physics, robot, scene, appearance, cameras, episode, mpc, rl, renderer, grasp, planner, modes, scorer", 0), 0u) << msg;
}

TEST_F(PipelineConfigTest, UnknownPluginIsAnErrorAtItsLine) {
  const std::string msg = error_of("schema_version: 1\nscorer:\n  plugin: oracel\n");
  EXPECT_EQ(msg.rfind("test.yaml:3:11: no plugin named 'oracel' (slot 'scorer')", 0), 0u) << msg;
  const std::string listed = msg.substr(msg.find("available scorer plugins: "));
  for (const char* name : {"constant", "oracle", "random", "time_linear"})
    EXPECT_NE(listed.substr(0, listed.find(';')).find(name), std::string::npos) << name << " in " << msg;
}

TEST_F(PipelineConfigTest, PluginOfWrongKindForSlot) {
  const std::string msg = error_of("schema_version: 1\nscorer: { plugin: mountain }\n");
  EXPECT_NE(msg.find("test.yaml:2:19: plugin 'mountain' (slot 'scorer') is a reward_curve plugin"), std::string::npos) << msg;
}

TEST_F(PipelineConfigTest, SyntaxErrorHasLine) {
  const std::string msg = error_of("schema_version: 1\nmodes:\n  - { plugin: success\nscorer: x\n");
  EXPECT_EQ(msg.rfind("test.yaml:4:", 0), 0u) << msg;
  EXPECT_NE(msg.find("YAML syntax error"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("tab"), std::string::npos) << "no tab in that file: " << msg;
}

// yaml-cpp calls a tab in the indentation whatever it could not parse next; the message names it.
TEST_F(PipelineConfigTest, ATabInTheIndentationIsNamed) {
  const std::string msg = error_of("schema_version: 1\nphysics:\n\tplugin: mujoco\n");
  EXPECT_EQ(msg.rfind("test.yaml:3:", 0), 0u) << msg;
  EXPECT_NE(msg.find("(line 3 is indented with a tab; YAML indents with spaces only)"), std::string::npos) << msg;
}

TEST_F(PipelineConfigTest, SchemaVersionRequiredAndChecked) {
  EXPECT_NE(error_of("scorer: constant\n").find("missing 'schema_version: 1'"), std::string::npos);
  EXPECT_EQ(error_of("schema_version: 7\n"),
            "test.yaml:1:17: unsupported schema_version '7'; this version of DenseReward reads "
            "schema_version 1");
  EXPECT_NE(error_of("").find("the config is empty"), std::string::npos);
  EXPECT_NE(error_of("- a\n- b\n").find("must be a mapping of sections"), std::string::npos);
}

TEST_F(PipelineConfigTest, DuplicateKeyRefused) {
  const std::string msg = error_of("schema_version: 1\nscorer: constant\nscorer: random\n");
  EXPECT_EQ(msg, "test.yaml:3:1: duplicate key 'scorer' (first given at line 2)");
}

TEST_F(PipelineConfigTest, StructureErrors) {
  EXPECT_NE(error_of("schema_version: 1\nmodes: { plugin: success }\n").find("'modes' must be a list"),
            std::string::npos);
  EXPECT_NE(error_of("schema_version: 1\nmodes: []\n").find("'modes' is an empty list"), std::string::npos);
  EXPECT_NE(error_of("schema_version: 1\nscorer: { value: 1 }\n").find("'scorer' needs a 'plugin:' key"),
            std::string::npos);
  EXPECT_NE(error_of("schema_version: 1\nscorer: [1, 2]\n").find("must be a mapping such as"),
            std::string::npos);
}

TEST_F(PipelineConfigTest, OverridesChangeValuesAndCreateKeys) {
  PipelineConfig cfg = parse(kGood, {"modes.0.curve.half_life=2.5", "modes.0.weight=7",
                                     "scorer.value=0.9"});
  EXPECT_DOUBLE_EQ(cfg.slot_list("modes")[0].child("curve")->params.get_double("half_life"), 2.5);
  EXPECT_DOUBLE_EQ(cfg.slot_list("modes")[0].extras.get_double("weight"), 7.0);
  EXPECT_DOUBLE_EQ(cfg.slot("scorer")->params.get_double("value"), 0.9);
  // A whole new section from the command line.
  PipelineConfig cfg2 = parse(kGood, {"scorer={plugin: random, seed: 4}"});
  EXPECT_EQ(cfg2.slot("scorer")->params.get_int("seed"), 4);
  // Appending to a list.
  PipelineConfig cfg3 = parse(kGood, {"modes.1={plugin: miss, weight: 2}"});
  EXPECT_EQ(cfg3.slot_list("modes").size(), 2u);
}

TEST_F(PipelineConfigTest, OverrideErrorsNameTheOverride) {
  EXPECT_EQ(error_of(kGood, {"modes.0.curve.half_life=-1"}).rfind(
                "--set modes.0.curve.half_life=-1: bad value for 'half_life'", 0),
            0u);
  EXPECT_EQ(error_of(kGood, {"scorer.valeu=1"}).rfind("--set scorer.valeu=1: unknown key 'valeu'", 0),
            0u);
  EXPECT_NE(error_of(kGood, {"modes.5.weight=1"}).find("index 5 is out of range: the list has 1 entries"),
            std::string::npos);
  EXPECT_NE(error_of(kGood, {"modes.x.weight=1"}).find("'x' must be a list index"), std::string::npos);
  EXPECT_THROW(parse_override("no_equals_sign"), ConfigError);
  EXPECT_THROW(parse_override("=3"), ConfigError);
}

TEST_F(PipelineConfigTest, RequireNamesTheMissingSlot) {
  PipelineConfig cfg = parse(kGood);
  try {
    (void)cfg.require("physics");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("test.yaml: this command needs a 'physics' section"),
              std::string::npos);
  }
}

TEST_F(PipelineConfigTest, MissingFile) {
  try {
    PipelineConfig::load("/no/such/config.yaml", {}, registry_);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/no/such/config.yaml: config file does not exist");
  }
}

TEST_F(PipelineConfigTest, PluginDeclaringAReservedKeyIsRefused) {
  const std::string msg = error_of(std::string("schema_version: 1\nmodes:\n  - plugin: reserved_mode\n    library: ") +
                                   DR_FIXTURE_BROKEN_DIR + "/reserved_param.so\n");
  EXPECT_NE(msg.find("declares a parameter 'weight', a key that the 'modes' slot reserves"), std::string::npos)
      << msg;
}

TEST_F(PipelineConfigTest, ShippedConfigsAreValid) {
  for (const char* name : {"default.yaml"}) {
    SCOPED_TRACE(name);
    EXPECT_NO_THROW(PipelineConfig::load(std::string(DR_SOURCE_DIR) + "/configs/" + name, {}, registry_));
  }
}

// A mode's label (its name:, else its plugin's name) is what its episodes record: two blocks never
// share one, a plugin from a `library:` that shadows a shipped one needs a name of its own, and a
// name may not be another mode plugin's.
TEST_F(PipelineConfigTest, ModeLabelsAreUniqueAndNeverAnotherModes) {
  const ConfigBlock named = parse("schema_version: 1\nmodes:\n  - plugin: success\n  - { plugin: success, name: careful }\n")
                                .slot_list("modes")[1];
  EXPECT_EQ(named.label(), "careful");
  EXPECT_EQ(parse(kGood).slot_list("modes")[0].label(), "success");
  EXPECT_NE(error_of("schema_version: 1\nmodes:\n  - plugin: success\n  - plugin: success\n")
                .find("test.yaml:4:5: modes[0] and modes[1] are both labelled 'success'"),
            std::string::npos);
  EXPECT_NE(error_of("schema_version: 1\nmodes:\n  - { plugin: success, name: miss }\n")
                .find("test.yaml:3:5: name 'miss' is the name of the failure mode in '"),
            std::string::npos);
  // A copy of the shipped miss mode, taken by library: from elsewhere, shadows the shipped one.
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "shadowing_mode";
  std::filesystem::create_directories(dir);
  const std::filesystem::path copy = dir / "densereward_miss_copy.so";
  std::filesystem::copy_file(std::string(DR_PLUGIN_DIR) + "/densereward_miss.so", copy,
                             std::filesystem::copy_options::overwrite_existing);
  const std::string shadowing = "schema_version: 1\nmodes:\n  - { plugin: miss, library: " + copy.string() + " }\n";
  const std::string e = error_of(shadowing);
  EXPECT_NE(e.find("test.yaml:3:5: plugin 'miss' from '" + copy.string() + "' has the name of the failure mode in '"),
            std::string::npos) << e;
  EXPECT_NE(e.find("give this block a 'name:' of its own (e.g. name: miss_custom)"), std::string::npos) << e;
  EXPECT_EQ(parse(shadowing, {"modes.0.name=my_miss"}).slot_list("modes")[0].label(), "my_miss");
}

// Sections are declared by their owners independently: two owners of one section, or one key
// declared twice, are refused naming them; the shipped schema has neither.
TEST_F(PipelineConfigTest, ASectionOrKeyDeclaredTwiceIsRefused) {
  EXPECT_NO_THROW(check_slots(pipeline_slots()));
  std::vector<SlotSpec> twice = pipeline_slots();
  twice.push_back(SlotSpec{"mpc", "", false, "another owner's mpc", {}, {}});
  try {
    check_slots(twice);
    ADD_FAILURE() << "two mpc sections were accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("declares the section 'mpc' twice"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("another owner's mpc"), std::string::npos) << e.what();
  }
  std::vector<SlotSpec> key_twice{SlotSpec{"episode", "", false, "episode", episode_params(), {}}};
  key_twice[0].extras.push_back(param_double("frame_hz", 10, 1, 100, "again"));
  try {
    check_slots(key_twice);
    ADD_FAILURE() << "episode.frame_hz declared twice was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("declares the key 'episode.frame_hz' twice"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace densereward
