// The loader: discovery, every refusal with its own message, creation through the interface.
#include "core/plugin_loader/plugin_registry.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "densereward/reward_curve.h"
#include "densereward/scorer.h"

namespace densereward {
namespace {

std::string broken(const std::string& name) {
  return std::string(DR_FIXTURE_BROKEN_DIR) + "/" + name + ".so";
}

// Runs `f`, expects a PluginLoadError, returns its text.
template <class F>
std::string refusal(F&& f) {
  try {
    f();
  } catch (const PluginLoadError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a PluginLoadError";
  return "";
}

TEST(PluginRegistry, ScanFindsTheShippedPlugins) {
  PluginRegistry r({DR_PLUGIN_DIR});
  r.scan();
  EXPECT_TRUE(r.failures().empty());
  std::vector<std::string> names;
  for (const FactoryInfo* f : r.factories()) names.push_back(f->kind + "/" + f->name);
  for (const char* expected : {"reward_curve/monotonic", "reward_curve/mountain",
                               "failure_mode/success", "scorer/constant", "scorer/time_linear",
                               "scorer/random"})
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
}

TEST(PluginRegistry, DeclaredParametersReachTheHost) {
  PluginRegistry r({DR_PLUGIN_DIR});
  const FactoryInfo& f = r.resolve("reward_curve", "mountain");
  ASSERT_EQ(f.params.size(), 3u);
  EXPECT_EQ(f.params[0].name, "half_life");
  EXPECT_EQ(f.params[0].type, DR_PARAM_DOUBLE);
  EXPECT_EQ(f.params[0].default_value, "0.8");
  ASSERT_TRUE(f.params[0].min && f.params[0].max);
  EXPECT_DOUBLE_EQ(*f.params[0].min, 0.01);
  EXPECT_DOUBLE_EQ(*f.params[0].max, 100.0);
  EXPECT_FALSE(f.params[0].doc.empty());
  EXPECT_EQ(f.interface_version, RewardCurve::kInterfaceVersion);
}

TEST(PluginRegistry, CreatesWorkingInstances) {
  PluginRegistry r({DR_PLUGIN_DIR});
  const FactoryInfo& f = r.resolve("scorer", "constant");
  Params p;
  p.set("value", 0.25);
  auto scorer = r.create<Scorer>(f, p);
  ScoreInput in;
  auto v = scorer->score(in);
  ASSERT_TRUE(v.is_ok());
  EXPECT_DOUBLE_EQ(*v, 0.25);
}

TEST(PluginRegistry, UnknownNameListsSearchPathAndAvailable) {
  PluginRegistry r({DR_PLUGIN_DIR, "/nonexistent/dir"});
  const std::string msg = refusal([&] { r.resolve("reward_curve", "mountian", "", "", "modes[0].curve"); });
  EXPECT_NE(msg.find("no plugin named 'mountian' (slot 'modes[0].curve')"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/nonexistent/dir"), std::string::npos) << msg;
  EXPECT_NE(msg.find("available reward_curve plugins: dip_recover, follow, monotonic, mountain, scaled"), std::string::npos) << msg;
}

TEST(PluginRegistry, MissingLibraryFileListsEveryPathTried) {
  PluginRegistry r({DR_PLUGIN_DIR});
  const std::string msg =
      refusal([&] { r.resolve("reward_curve", "x", "libnope.so", "/some/config/dir"); });
  EXPECT_NE(msg.find("plugin library 'libnope.so' for plugin 'x' not found; tried:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/some/config/dir/libnope.so"), std::string::npos) << msg;
  EXPECT_NE(msg.find(std::string(DR_PLUGIN_DIR) + "/libnope.so"), std::string::npos) << msg;
  EXPECT_NE(msg.find("available reward_curve plugins: dip_recover, follow, monotonic, mountain, scaled"), std::string::npos) << msg;
}

TEST(PluginRegistry, RefusesLibraryWithoutEntrySymbol) {
  PluginRegistry r({});
  const std::string msg = refusal([&] { r.load_library(broken("no_entry")); });
  EXPECT_NE(msg.find("is not a DenseReward plugin: entry symbol 'densereward_plugin_entry' is missing"),
            std::string::npos) << msg;
}

TEST(PluginRegistry, RefusesOtherAbiMajor) {
  PluginRegistry r({});
  const std::string msg = refusal([&] { r.load_library(broken("abi_major")); });
  EXPECT_NE(msg.find("was built for plugin ABI 3.0 but this host speaks ABI 2.0 (major versions differ)"),
            std::string::npos) << msg;
}

TEST(PluginRegistry, RefusesNewerAbiMinor) {
  PluginRegistry r({});
  const std::string msg = refusal([&] { r.load_library(broken("abi_minor")); });
  EXPECT_NE(msg.find("needs plugin ABI 2.1, newer than this host's ABI 2.0"), std::string::npos) << msg;
}

TEST(PluginRegistry, RefusesOtherToolchain) {
  PluginRegistry r({});
  const std::string msg = refusal([&] { r.load_library(broken("toolchain")); });
  EXPECT_NE(msg.find("was built with toolchain 'othercc99/libother' but this host with '" +
                     std::string(DENSEREWARD_TOOLCHAIN_TAG) + "'"),
            std::string::npos) << msg;
}

TEST(PluginRegistry, RefusesNameRegisteredByTwoLibraries) {
  PluginRegistry r({DR_FIXTURE_DUP_DIR});
  const std::string msg = refusal([&] { r.resolve("reward_curve", "dup_curve"); });
  EXPECT_NE(msg.find("plugin name 'dup_curve' is registered by more than one library"), std::string::npos) << msg;
  EXPECT_NE(msg.find("dup_a.so"), std::string::npos) << msg;
  EXPECT_NE(msg.find("dup_b.so"), std::string::npos) << msg;
}

TEST(PluginRegistry, ExplicitLibraryDisambiguatesADuplicate) {
  PluginRegistry r({DR_FIXTURE_DUP_DIR});
  const FactoryInfo& f = r.resolve("reward_curve", "dup_curve", "dup_b.so");
  EXPECT_EQ(f.library_name, "dup_b");
  // Not silently: the other library's plugin of that name is shadowed, and the registry says so.
  ASSERT_EQ(r.warnings().size(), 1u);
  EXPECT_NE(r.warnings()[0].find("is taken from '"), std::string::npos) << r.warnings()[0];
  EXPECT_NE(r.warnings()[0].find("dup_b.so' (library:), which shadows the plugin of that name in '"), std::string::npos)
      << r.warnings()[0];
  EXPECT_NE(r.warnings()[0].find("dup_a.so'"), std::string::npos) << r.warnings()[0];
  r.resolve("reward_curve", "dup_curve", "dup_b.so");
  EXPECT_EQ(r.warnings().size(), 1u) << "each warning once";
}

TEST(PluginRegistry, RefusesFactoryOfWrongKind) {
  PluginRegistry r({DR_PLUGIN_DIR});
  const std::string msg = refusal([&] { r.resolve("physics", "monotonic", "", "", "physics"); });
  EXPECT_NE(msg.find("plugin 'monotonic' (slot 'physics') is a reward_curve plugin, but this slot "
                     "needs a physics plugin"),
            std::string::npos) << msg;
}

TEST(PluginRegistry, RefusesOtherInterfaceVersion) {
  PluginRegistry r({});
  const LoadedLibrary& lib = r.load_library(broken("interface_version"));
  const std::string msg = refusal([&] { r.create<RewardCurve>(lib.factories.at(0), Params{}); });
  EXPECT_NE(msg.find("implements reward_curve interface version 99 but this host needs version 1"),
            std::string::npos) << msg;
}

TEST(PluginRegistry, ConstructorExceptionBecomesAnError) {
  PluginRegistry r({});
  const LoadedLibrary& lib = r.load_library(broken("throwing"));
  const std::string msg = refusal([&] { r.create<RewardCurve>(lib.factories.at(0), Params{}); });
  EXPECT_NE(msg.find("plugin 'throwing_curve'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("could not be created: fixture: refuses to start"), std::string::npos) << msg;
}

TEST(PluginRegistry, FactoryErrorValueIsReported) {
  PluginRegistry r({});
  const LoadedLibrary& lib = r.load_library(broken("returns_error"));
  const std::string msg = refusal([&] { r.create<RewardCurve>(lib.factories.at(0), Params{}); });
  EXPECT_NE(msg.find("could not be created: fixture: the licence file is missing"), std::string::npos) << msg;
}

TEST(PluginRegistry, ScanRecordsBrokenLibrariesWithoutHidingGoodOnes) {
  PluginRegistry r({DR_FIXTURE_BROKEN_DIR, DR_PLUGIN_DIR});
  r.scan();
  EXPECT_EQ(r.failures().size(), 4u);  // abi_major, abi_minor, toolchain, no_entry
  EXPECT_NO_THROW(r.resolve("reward_curve", "monotonic"));
  const std::string msg = refusal([&] { r.resolve("reward_curve", "abi_major_curve"); });
  EXPECT_NE(msg.find("(not loaded: "), std::string::npos) << msg;
}

TEST(PluginRegistry, LoadingTwiceReturnsTheSameLibrary) {
  PluginRegistry r({});
  const std::string path = std::string(DR_PLUGIN_DIR) + "/densereward_mountain.so";
  const LoadedLibrary& a = r.load_library(path);
  const LoadedLibrary& b = r.load_library(path);
  EXPECT_EQ(&a, &b);
}

TEST(PluginRegistry, EnvironmentPathComesAfterCommandLine) {
  ::setenv("DENSEREWARD_PLUGIN_PATH", "/env/one:/env/two", 1);
  const auto dirs = PluginRegistry::default_search_dirs({"/cli/dir"});
  ::unsetenv("DENSEREWARD_PLUGIN_PATH");
  ASSERT_GE(dirs.size(), 4u);
  EXPECT_EQ(dirs[0], "/cli/dir");
  EXPECT_EQ(dirs[1], "/env/one");
  EXPECT_EQ(dirs[2], "/env/two");
}

}  // namespace
}  // namespace densereward
