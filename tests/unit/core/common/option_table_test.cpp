// OptionTable (core/common/option_table.h): one description of an options struct gives its keys
// with the struct's defaults, its reader and its JSON, for every kind of field.
#include "core/common/option_table.h"

#include <gtest/gtest.h>

#include "core/config/param_values.h"

namespace densereward {
namespace {

struct Inner {
  double gain = 0.25;
};
struct Toy {
  double rate = 1.5;
  int count = 3;
  std::uint64_t seed = 7;
  bool on = true;
  std::string name = "toy";
  std::string side = "left";
  std::vector<std::string> tags{"a", "b"};
  std::vector<double> weights{0.5, 2};
  Eigen::Vector2d range{0.1, 0.4};
  Vec3 where{1, 2, 3};
  Inner inner;
};

const OptionTable<Toy>& toy_table() {
  static const OptionTable<Toy> t =
      OptionTable<Toy>("toy", "a section for the test")
          .number("rate", &Toy::rate, 0.0, 10.0, "a rate")
          .integer("count", &Toy::count, 0, 100, "a count")
          .integer("seed", &Toy::seed, 0, {}, "a seed")
          .flag("on", &Toy::on, "a switch")
          .text("name", &Toy::name, "a name")
          .choice("side", &Toy::side, {"left", "right"}, "a side")
          .texts("tags", &Toy::tags, "tags")
          .numbers("weights", &Toy::weights, 0.0, {}, "weights")
          .vector("range", &Toy::range, 0.0, 1.0, "a [low, high] range", true)
          .vector("where", &Toy::where, {}, {}, "a point")
          .number("gain", [](Toy& o) -> double& { return o.inner.gain; }, 0.0, 1.0, "a member's member")
          .check([](const Toy& o) {
            if (o.count > 50 && !o.on) throw ConfigError("toy.count: above 50 only with toy.on");
          });
  return t;
}

// A checked section as the config loader leaves it: every key, defaults filled in, `given` over them.
Params section_with(const std::map<std::string, ParamValue>& given) {
  Params p;
  for (const ParamSpec& s : toy_table().params()) {
    ParamValue v;
    std::string why;
    EXPECT_TRUE(default_param_value(s, v, why)) << s.name << ": " << why;
    p.set(s.name, v);
  }
  for (const auto& [k, v] : given) p.set(k, v);
  return p;
}

TEST(OptionTable, KeysCarryTheStructsDefaultsRangesAndDocs) {
  const ParamList keys = toy_table().params();
  ASSERT_EQ(keys.size(), 11u);
  EXPECT_EQ(keys[0].name, "rate");
  EXPECT_EQ(keys[0].default_value, "1.5");
  EXPECT_EQ(*keys[0].max, 10.0);
  EXPECT_EQ(keys[1].type, DR_PARAM_INT);
  EXPECT_EQ(keys[2].default_value, "7");
  EXPECT_EQ(keys[3].default_value, "true");
  EXPECT_EQ(keys[5].choices, (std::vector<std::string>{"left", "right"}));
  EXPECT_EQ(keys[8].default_value, "[0.1, 0.4]");
  EXPECT_EQ(keys[9].default_value, "[1, 2, 3]");
  EXPECT_EQ(keys[10].name, "gain");
  EXPECT_EQ(keys[10].default_value, "0.25");
  EXPECT_EQ(keys[10].doc, "a member's member");
  EXPECT_EQ(toy_table().section(), "toy");
}

TEST(OptionTable, ReadsASectionAndWritesItsJson) {
  const Toy o = toy_table().read(section_with({{"rate", 2.5}, {"count", std::int64_t{9}}, {"gain", 0.5},
                                                {"range", std::vector<double>{0.2, 0.3}}}));
  EXPECT_EQ(o.rate, 2.5);
  EXPECT_EQ(o.count, 9);
  EXPECT_EQ(o.seed, 7u);
  EXPECT_EQ(o.inner.gain, 0.5);
  EXPECT_EQ(o.range, Eigen::Vector2d(0.2, 0.3));
  EXPECT_EQ(o.where, Vec3(1, 2, 3));
  const Json j = toy_table().json(o);
  EXPECT_EQ(j["count"], 9);
  EXPECT_EQ(j["gain"], 0.5);
  EXPECT_EQ(j["range"], Json::array({0.2, 0.3}));
  EXPECT_EQ(j["tags"], Json::array({"a", "b"}));
  EXPECT_EQ(j.begin().key(), "rate") << "keys in the table's order";
}

TEST(OptionTable, RefusesAVectorOfAnotherSizeARangeHighToLowAndABrokenRule) {
  auto message = [](const Params& p, const std::string& where = "") {
    try {
      (void)toy_table().read(p, where);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message(section_with({{"where", std::vector<double>{1, 2}}})), "toy.where needs 3 numbers, got 2");
  EXPECT_EQ(message(section_with({{"where", std::vector<double>{1, 2}}}), "toys[1]"), "toys[1].where needs 3 numbers, got 2");
  EXPECT_NE(message(section_with({{"range", std::vector<double>{0.4, 0.1}}})).find("toy.range: [0.400000, 0.100000] is given high to low"),
            std::string::npos);
  EXPECT_EQ(message(section_with({{"count", std::int64_t{60}}, {"on", false}})), "toy.count: above 50 only with toy.on");
}

}  // namespace
}  // namespace densereward
