// The report's SVG curves put phases and events where the frames say, and its writer checks every
// input before writing: a synthetic dataset and a real evaluation of it.
#include "core/report/html_report.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/common/errors.h"
#include "core/dataset/hdf5_writer.h"
#include "core/evaluation/evaluator.h"
#include "core/plugin_loader/plugin_registry.h"

namespace densereward {
namespace {

namespace fs = std::filesystem;

std::string x_of(double frame, int frames) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", kCurveLeft + (kCurveWidth - kCurveLeft - kCurveRight) * frame / (frames - 1));
  return buf;
}

CurveData ramp(int n) {
  CurveData c;
  for (int t = 0; t < n; ++t) {
    c.rewards.push_back(static_cast<float>(t) / static_cast<float>(n - 1));
    c.progress.push_back(c.rewards.back());
    c.phases.push_back(static_cast<signed char>(t < n / 2 ? 0 : 1));
  }
  c.title = "demo_0 (collision)";
  return c;
}

TEST(CurveSvg, MarksFaultsAndEventsAtTheirFramesAndNamesEveryPhase) {
  CurveData c = ramp(41);
  c.events = {{"contact", 10}, {"collision", 30}};
  c.fault_event = 1;  // the collision: where the mode says the episode failed
  const std::string svg = curve_svg(c);
  EXPECT_NE(svg.find("<line x1=\"" + x_of(30, 41) + "\""), std::string::npos) << "collision line not at frame 30";
  EXPECT_NE(svg.find("<line x1=\"" + x_of(10, 41) + "\""), std::string::npos) << "contact line not at frame 10";
  EXPECT_NE(svg.find("collision (fault)"), std::string::npos);
  EXPECT_EQ(svg.find("contact (fault)"), std::string::npos) << "a contact is not a fault";
  EXPECT_NE(svg.find(">reach</text>"), std::string::npos);
  EXPECT_NE(svg.find(">grasp</text>"), std::string::npos);
  EXPECT_NE(svg.find("stroke-dasharray=\"3 2\""), std::string::npos) << "non-fault events are dashed";
  EXPECT_EQ(svg.find("class=\"predicted\""), std::string::npos);
  // The reward polyline ends at 1.0 on the last frame: the top of the plot area, right edge.
  EXPECT_NE(svg.find(x_of(40, 41) + ",30.0 \"/>"), std::string::npos);
}

TEST(CurveSvg, PredictionsBreakWhereTheScorerFailed) {
  const CurveData c = ramp(6);
  const std::vector<double> p{0.1, 0.2, std::nan(""), 0.4, 0.5, 0.6};
  const std::string svg = curve_svg(c, &p, "oracle");
  size_t count = 0;
  for (size_t at = svg.find("class=\"predicted\""); at != std::string::npos; at = svg.find("class=\"predicted\"", at + 1))
    ++count;
  EXPECT_EQ(count, 2u) << "one polyline before the failed frame, one after";
  EXPECT_NE(svg.find(">oracle</text>"), std::string::npos) << "the legend names the scorer";
}

EpisodeResult synthetic(const std::string& mode, int n, int fault_frame) {
  EpisodeResult r;
  r.accepted = true;
  r.record.failure_mode = mode;
  r.record.source = "mujoco";
  r.record.instruction = "put the lemon in the bowl";
  r.record.seed = 7;
  r.camera_names = {"exterior"};
  r.images.resize(1);
  for (int t = 0; t < n; ++t) {
    Image im;
    im.width = im.height = 4;
    im.pixels.assign(4 * 4 * 3, static_cast<std::uint8_t>(10 * t));
    r.images[0].push_back(im);
    FrameRecord f;
    f.reward = f.progress = static_cast<double>(t) / (n - 1);
    f.phase = t < n / 2 ? Phase::kReach : Phase::kGrasp;
    f.joint_positions = VecX::Zero(7);
    f.joint_velocities = VecX::Zero(7);
    f.action = VecX::Zero(8);
    r.record.frames.push_back(f);
  }
  if (fault_frame >= 0) {
    r.record.events.add({"collision", fault_frame, fault_frame * 0.05, "arm / table"});
    if (mode != "success") r.curve_anchors["failure"] = fault_frame;  // what the collision mode names
  }
  return r;
}

struct Fixture {
  std::string dir, dataset, eval;
};

// A dataset of a success and a collision, and the time_linear scorer's evaluation of it.
Fixture make_fixture() {
  Fixture f;
  f.dir = ::testing::TempDir() + "report_" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::remove_all(f.dir);
  f.dataset = f.dir + "/ds";
  f.eval = f.dir + "/eval";
  fs::create_directories(f.dataset);
  fs::create_directories(f.eval);
  {
    Hdf5ShardWriter w(f.dataset + "/data_000.hdf5", "{}");
    // The success touches the object after release (a collision event its mode does not call a failure).
    w.write(0, synthetic("success", 20, 15), "d");
    w.write(1, synthetic("collision", 12, 8), "d");
  }
  PluginRegistry reg(std::vector<std::string>{DR_PLUGIN_DIR});
  const FactoryInfo& fi = reg.resolve("scorer", "time_linear");
  auto scorer = reg.create<Scorer>(fi, Params{});
  DatasetReader data(f.dataset);
  EvalOptions eo;
  std::ofstream(f.eval + "/eval.json") << eval_json(evaluate(data, *scorer, "time_linear", eo));
  return f;
}

nlohmann::json report_data(const std::string& out) {
  std::ifstream in(out + "/data/report.js");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  return nlohmann::json::parse(s.substr(s.find('=') + 1, s.rfind(';') - s.find('=') - 1));
}

TEST(HtmlReport, WritesPagesCurvesAndEpisodeRecords) {
  const Fixture f = make_fixture();
  ReportOptions o;
  o.dataset = f.dataset;
  o.eval_dirs = {f.eval};
  o.out = f.dir + "/report";
  int last = 0;
  const ReportSummary s = write_report(o, [&](int done, int total) {
    EXPECT_EQ(total, 2);
    last = done;
  });
  EXPECT_EQ(last, 2);
  EXPECT_EQ(s.episodes, 2);
  EXPECT_EQ(s.videos, 0);
  EXPECT_EQ(s.curves, 4);
  for (const char* p : {"index.html", "report.css", "report.js", "curves/demo_0.svg", "curves/demo_1.svg",
                        "curves/time_linear/demo_1.svg"})
    EXPECT_TRUE(fs::exists(o.out + "/" + p)) << p;
  const nlohmann::json r = report_data(o.out);
  ASSERT_EQ(r["episodes"].size(), 2u);
  const auto& coll = r["episodes"][1];
  EXPECT_EQ(coll["mode"], "collision");
  EXPECT_EQ(coll["fault"]["frame"], 8);
  EXPECT_EQ(coll["fault"]["phase"], "grasp") << "frame 8 of 12 is in the second half: grasp";
  EXPECT_EQ(coll["fault"]["type"], "collision");
  EXPECT_TRUE(r["episodes"][0]["fault"].is_null()) << "a collision in a success episode is no fault";
  std::ifstream success_svg(o.out + "/curves/demo_0.svg"), collision_svg(o.out + "/curves/demo_1.svg");
  std::stringstream a, b;
  a << success_svg.rdbuf();
  b << collision_svg.rdbuf();
  EXPECT_EQ(a.str().find("(fault)"), std::string::npos) << a.str();
  EXPECT_NE(a.str().find(">collision</text>"), std::string::npos) << "the event is still drawn, dashed";
  EXPECT_NE(b.str().find("collision (fault)"), std::string::npos);
  EXPECT_EQ(r["episodes"][0]["phases"], nlohmann::json::parse(R"([["reach", 0], ["grasp", 10]])"));
  // time_linear is exact on a linear success and wrong on the collision: the collision is worst.
  EXPECT_EQ(r["scorers"][0]["worst"], nlohmann::json::parse("[1, 0]"));
  std::ifstream in(o.out + "/index.html");
  std::stringstream html;
  html << in.rdbuf();
  EXPECT_NE(html.str().find("<th scope=\"row\">time_linear</th>"), std::string::npos);
  EXPECT_NE(html.str().find("<h2 id=\"evaluation-h\">Evaluation</h2>"), std::string::npos);
  EXPECT_NE(html.str().find("<a href=\"#evaluation\">Evaluation</a>"), std::string::npos);
  EXPECT_NE(html.str().find("Episodes per source and failure mode"), std::string::npos);
}

TEST(HtmlReport, RefusesAnEvaluationOfAnotherDatasetBeforeWritingAnything) {
  const Fixture f = make_fixture();
  // Cut one prediction: the frame counts no longer match the dataset's.
  nlohmann::json ev;
  std::ifstream(f.eval + "/eval.json") >> ev;
  ev["episodes"][1]["predicted"].erase(0);
  std::ofstream(f.eval + "/eval.json") << ev.dump();
  ReportOptions o;
  o.dataset = f.dataset;
  o.eval_dirs = {f.eval};
  o.out = f.dir + "/report";
  try {
    write_report(o, nullptr);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("eval.json': episode 1 has 11 predictions but 12 frames"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(o.out)) << "nothing may be written when an input is refused";
  o.eval_dirs.clear();
  o.out = f.dataset;
  EXPECT_THROW(write_report(o, nullptr), ConfigError) << "the report may not be written into the dataset";
}

}  // namespace
}  // namespace densereward
