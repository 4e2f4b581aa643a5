// YAML -> declared parameter values, for every parameter type.
#include "core/config/param_values.h"

#include <gtest/gtest.h>

namespace densereward {
namespace {

ParamValue ok(const std::string& yaml, const ParamSpec& spec) {
  ParamValue v;
  std::string why;
  EXPECT_TRUE(to_param_value(YAML::Load(yaml), spec, v, why)) << why;
  return v;
}
std::string bad(const std::string& yaml, const ParamSpec& spec) {
  ParamValue v;
  std::string why;
  EXPECT_FALSE(to_param_value(YAML::Load(yaml), spec, v, why)) << yaml;
  return why;
}

TEST(ParamValues, Bool) {
  auto s = param_bool("flag", false, "");
  EXPECT_EQ(std::get<bool>(ok("true", s)), true);
  EXPECT_EQ(std::get<bool>(ok("no", s)), false);
  EXPECT_EQ(bad("maybe", s), "expected bool, got 'maybe'");
}

TEST(ParamValues, IntRejectsFractionsAndRange) {
  auto s = param_int("n", 3, 1, 10, "");
  EXPECT_EQ(std::get<std::int64_t>(ok("7", s)), 7);
  EXPECT_EQ(bad("2.5", s), "expected int in [1, 10], got '2.5'");
  EXPECT_EQ(bad("11", s), "expected int in [1, 10], got '11'");
}

TEST(ParamValues, DoubleAcceptsIntegersAndChecksRange) {
  auto s = param_double("x", 0.5, 0.0, {}, "");
  EXPECT_DOUBLE_EQ(std::get<double>(ok("2", s)), 2.0);
  EXPECT_DOUBLE_EQ(std::get<double>(ok("1e-3", s)), 1e-3);
  EXPECT_EQ(bad("-0.1", s), "expected double >= 0, got '-0.1'");
  EXPECT_EQ(bad("[1]", s), "expected double >= 0, got a list");
  EXPECT_EQ(bad(".nan", s), "expected double >= 0, got '.nan'");
}

TEST(ParamValues, ChoiceListsChoices) {
  auto s = param_choice("algo", "RRTConnect", {"RRTConnect", "PRM"}, "");
  EXPECT_EQ(std::get<std::string>(ok("PRM", s)), "PRM");
  EXPECT_EQ(bad("RRT", s), "expected one of: RRTConnect, PRM, got 'RRT'");
}

TEST(ParamValues, Lists) {
  auto d = param_doubles("xyz", {0, 0, 1}, -1.0, 1.0, "");
  EXPECT_EQ(std::get<std::vector<double>>(ok("[0.5, -1, 1]", d)), (std::vector<double>{0.5, -1, 1}));
  EXPECT_EQ(bad("[0, 2]", d), "expected list of numbers each in [-1, 1], got element 1 = '2'");
  auto s = param_strings("names", {"a"}, "");
  EXPECT_EQ(std::get<std::vector<std::string>>(ok("[can, cup]", s)),
            (std::vector<std::string>{"can", "cup"}));
}

TEST(ParamValues, DefaultsParseAndPrintBack) {
  for (const ParamSpec& s :
       {param_double("a", 0.8, {}, {}, ""), param_int("b", 4, {}, {}, ""), param_bool("c", true, ""),
        param_doubles("d", {1.5, 2}, {}, {}, ""), param_string("e", "", ""),
        param_choice("f", "x", {"x", "y"}, "")}) {
    ParamValue v;
    std::string why;
    ASSERT_TRUE(default_param_value(s, v, why)) << s.name << ": " << why;
    EXPECT_EQ(param_value_text(v), s.default_value.empty() ? "\"\"" : s.default_value) << s.name;
  }
}

}  // namespace
}  // namespace densereward
