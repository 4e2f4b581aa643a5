// MPC on MuJoCo: the 28 candidates, the ideal row as the lower bound, the oracle steering the
// hand toward the object, the gripper toggle touching only the gripper, reproducible episodes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/common/errors.h"
#include "core/mpc/mpc_runner.h"
#include "integration/support/world_fixture.h"

namespace densereward {
namespace {

struct Mpc {
  Mpc()
      : registry({DR_PLUGIN_DIR}),
        config(PipelineConfig::load(std::string(DR_SOURCE_DIR) + "/configs/mpc.yaml",
                                    {parse_override("mpc.steps=3"), parse_override("mpc.episodes=1")}, registry)),
        factory(config.world()) {
    const ConfigBlock& p = config.require("physics");
    const ConfigBlock& r = config.require("renderer");
    physics = registry.create<PhysicsBackend>(*p.factory, p.params);
    renderer = registry.create<Renderer>(*r.factory, r.params);
    video = registry.create<Renderer>(*r.factory, r.params);
    options = mpc_options(config.require("mpc").extras);
    episode = episode_options(config.require("episode").extras);
  }
  MpcRunner runner() { return MpcRunner(factory, options, episode, {{physics.get(), renderer.get()}}, video.get(), "mujoco"); }
  PluginPtr<PhysicsBackend> physics_again() {
    const ConfigBlock& p = config.require("physics");
    return registry.create<PhysicsBackend>(*p.factory, p.params);
  }
  PluginPtr<Renderer> renderer_again() {
    const ConfigBlock& r = config.require("renderer");
    return registry.create<Renderer>(*r.factory, r.params);
  }
  PluginPtr<Scorer> scorer(const std::string& name) {
    const FactoryInfo& f = registry.resolve("scorer", name);
    Params p;
    if (name == "random") p.set("seed", std::int64_t{3});
    if (name == "constant") p.set("value", 0.5);
    return registry.create<Scorer>(f, p);
  }
  PluginRegistry registry;
  PipelineConfig config;
  WorldFactory factory;
  PluginPtr<PhysicsBackend> physics;
  PluginPtr<Renderer> renderer, video;
  MpcOptions options;
  EpisodeOptions episode;
};

TEST(Mpc, TwentyEightCandidates) {
  const auto c = candidate_actions(0.05, 0.4);
  ASSERT_EQ(c.size(), 28u);
  ASSERT_EQ(static_cast<int>(c.size()), kCandidateActions);
  EXPECT_TRUE(c.back().toggle_gripper);
  for (size_t i = 0; i < 27; ++i) {
    EXPECT_FALSE(c[i].toggle_gripper);
    EXPECT_EQ(c[i].duration, 0.4);
    EXPECT_NEAR(c[i].translation.cwiseAbs().maxCoeff(), i == 13 ? 0.0 : 0.05, 1e-12);
    for (size_t j = 0; j < i; ++j) EXPECT_FALSE(c[i].translation.isApprox(c[j].translation)) << i << " " << j;
  }
  EXPECT_EQ(c[1].translation.x(), 0.0) << "x varies fastest: candidate 1 is (0, -d, -d)";
  EXPECT_EQ(c[1].translation.y(), -0.05);
}

TEST(Mpc, IdealIsTheLowerBoundAndTheOracleSteersTowardTheObject) {
  Mpc m;
  MpcRunner runner = m.runner();
  const MpcEpisode ideal = runner.run("can", 1, nullptr);
  auto oracle = m.scorer("oracle");
  const MpcEpisode o = runner.run("can", 1, oracle.get());
  auto random = m.scorer("random");
  const MpcEpisode r = runner.run("can", 1, random.get());
  auto linear = m.scorer("time_linear");
  const MpcEpisode l = runner.run("can", 1, linear.get());
  EXPECT_EQ(ideal.start_distance, o.start_distance);  // identical starting states
  EXPECT_EQ(ideal.start_distance, r.start_distance);
  for (const MpcEpisode* e : {&o, &r, &l}) EXPECT_LE(ideal.d_min, e->d_min + 1e-9);
  EXPECT_LT(o.d_min, ideal.start_distance - 0.1) << "three oracle steps of 5 cm should close in by > 10 cm";
  ASSERT_EQ(o.steps.size(), 3u);
  EXPECT_EQ(o.frames.size(), 4u);
}

TEST(Mpc, GripperToggleChangesTheGripperAndNothingElse) {
  Mpc m;
  MpcRunner runner = m.runner();
  const MpcEpisode ep = runner.run("cup", 2, nullptr);
  ASSERT_FALSE(ep.steps.empty());
  const MpcStep& first = ep.steps[0];
  const CandidateOutcome& still = first.candidates[13];  // zero translation
  const CandidateOutcome& toggle = first.candidates[27];
  EXPECT_LT((toggle.arm - still.arm).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_GT(still.opening - toggle.opening, 0.03);  // it closed the open gripper
}

TEST(Mpc, SameSeedSameEpisode) {
  Mpc m;
  MpcRunner runner = m.runner();
  auto oracle = m.scorer("oracle");
  const MpcEpisode a = runner.run("lemon", 4, oracle.get());
  const MpcEpisode b = runner.run("lemon", 4, oracle.get());
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (size_t i = 0; i < a.steps.size(); ++i) {
    EXPECT_EQ(a.steps[i].chosen, b.steps[i].chosen);
    EXPECT_EQ(a.steps[i].distance, b.steps[i].distance);
  }
  EXPECT_EQ(a.frames.back().pixels, b.frames.back().pixels);
}


// Ties are broken at random, seeded: a constant scorer ties every candidate, and its choices are
// neither always the first candidate nor different between two runs of the same scene; over many
// scenes and steps each of 28 tied candidates is taken about as often as the others.
TEST(Mpc, TiesAreBrokenUniformlyAtRandomSeededBySceneAndStep) {
  Mpc m;
  MpcRunner runner = m.runner();
  auto constant = m.scorer("constant");
  const MpcEpisode a = runner.run("can", 5, constant.get());
  const MpcEpisode b = runner.run("can", 5, constant.get());
  ASSERT_EQ(a.steps.size(), 3u);
  bool all_first = true;
  for (size_t i = 0; i < a.steps.size(); ++i) {
    EXPECT_EQ(a.steps[i].tied, 28) << "a constant ties every candidate";
    EXPECT_EQ(a.steps[i].chosen, b.steps[i].chosen) << "the same scene and step take the same candidate";
    all_first = all_first && a.steps[i].chosen == 0;
  }
  EXPECT_FALSE(all_first) << "a tie took the first candidate every time";
  std::vector<int> counts(28, 0);
  const int draws = 28 * 500;
  for (int k = 0; k < draws; ++k) ++counts[static_cast<size_t>(break_tie(1000 + static_cast<std::uint64_t>(k / 7), k % 7, 28))];
  // Chi-square with 27 degrees of freedom: its 99.9th percentile is 55.5.
  double chi2 = 0;
  for (int c : counts) chi2 += (c - 500.0) * (c - 500.0) / 500.0;
  EXPECT_LT(chi2, 55.5) << "tie-breaking is not uniform";
  EXPECT_EQ(break_tie(7, 2, 1), 0);
  EXPECT_THROW(break_tie(7, 2, 0), RunError);
}

// The built-in oracle rows: oracle_label scores a candidate by the label the dataset gives its
// state (the follow curve of the tracker's progress), oracle_distance by 1 - d/d0.
TEST(Mpc, CandidatesCarryTheDatasetLabelOfTheirState) {
  Mpc m;
  MpcRunner runner = m.runner();
  const MpcEpisode ep = runner.run("can", 1, nullptr, MpcBuiltin::kOracleLabel);
  EXPECT_LT(ep.d_min, ep.start_distance - 0.1);
  const MpcStep& s = ep.steps.at(0);
  size_t closest = 0, furthest = 0;
  for (size_t i = 0; i < 27; ++i) {
    if (s.candidates[i].distance < s.candidates[closest].distance) closest = i;
    if (s.candidates[i].distance > s.candidates[furthest].distance) furthest = i;
    EXPECT_GE(s.candidates[i].label, 0.0);
    EXPECT_LE(s.candidates[i].label, 0.2 + 1e-9) << "Reach: at most the reach span";
  }
  EXPECT_GT(s.candidates[closest].label, s.candidates[furthest].label + 0.01);
  EXPECT_EQ(s.chosen, static_cast<int>(closest)) << "the label rises as the hand closes in";
  const MpcEpisode d = runner.run("can", 1, nullptr, MpcBuiltin::kOracleDistance);
  EXPECT_EQ(d.steps.at(0).chosen, static_cast<int>(closest));
  EXPECT_GT(d.steps.at(0).spread, s.spread) << "1 - d/d0 spans five times the reach label";
}

// A scorer that keeps the pixels of candidate 0's history frames at each step.
class HistoryRecorder final : public Scorer {
 public:
  [[nodiscard]] int history_length() const override { return 2; }
  [[nodiscard]] double history_stride() const override { return 0.2; }
  Result<double> score(const ScoreInput&) override { return 0.5; }
  std::vector<Result<double>> score_batch(std::span<const ScoreInput> in) override {
    std::vector<std::vector<std::uint8_t>> h;
    for (const ImageView& v : in[0].history) h.emplace_back(v.data, v.data + v.stride() * static_cast<size_t>(v.height));
    history.push_back(h);
    current.emplace_back(in[0].current.data, in[0].current.data + in[0].current.stride() * static_cast<size_t>(in[0].current.height));
    return std::vector<Result<double>>(in.size(), Result<double>(0.5));
  }
  std::vector<std::vector<std::vector<std::uint8_t>>> history;
  std::vector<std::vector<std::uint8_t>> current;
};

// History by time in MPC: 0.2 s apart before a candidate's end (0.4 s after the step starts) are
// the step's start (the executed past) and the candidate's own mid-motion frame.
TEST(Mpc, HistoryIsPickedByTimeFromThePastAndTheCandidatesOwnMotion) {
  Mpc m;
  MpcRunner runner = m.runner();
  HistoryRecorder r;
  const MpcEpisode ep = runner.run("can", 1, &r);
  ASSERT_EQ(r.history.size(), 3u);
  auto pixels = [](const Image& i) { return i.pixels; };
  EXPECT_EQ(r.history[0][0], pixels(ep.frames[0])) << "t - 0.4 s of step 0: the start";
  EXPECT_NE(r.history[0][1], pixels(ep.frames[0])) << "t - 0.2 s: the candidate's own motion";
  EXPECT_NE(r.history[0][1], r.current[0]);
  EXPECT_EQ(r.history[1][0], pixels(ep.frames[1])) << "t - 0.4 s of step 1: the end of the executed step 0";
  EXPECT_EQ(r.history[2][0], pixels(ep.frames[2]));
}

// A scorer that sees images: the mean brightness of the current frame, so that a frame rendered
// wrongly (a GL context current in another thread) changes the choice.
class Brightness final : public Scorer {
 public:
  [[nodiscard]] int preferred_image_size() const override { return 48; }
  Result<double> score(const ScoreInput& in) override {
    double sum = 0;
    const size_t n = in.current.stride() * static_cast<size_t>(in.current.height);
    for (size_t i = 0; i < n; ++i) sum += in.current.data[i];
    return sum / static_cast<double>(n) / 255.0;
  }
};

// The scorer sees its cameras at its own size while the video keeps mpc.camera's configured size
// (the video has a renderer of its own); MPC without one is refused.
class SizeRecorder final : public Scorer {
 public:
  [[nodiscard]] int preferred_image_size() const override { return 48; }
  Result<double> score(const ScoreInput& in) override {
    sizes.push_back(in.current.width);
    return 0.5;
  }
  std::vector<int> sizes;
};
TEST(Mpc, ScorerSeesItsSizeAndTheVideoTheCamerasSize) {
  Mpc m;
  MpcRunner runner = m.runner();
  SizeRecorder r;
  const MpcEpisode ep = runner.run("cup", 3, &r);
  ASSERT_FALSE(r.sizes.empty());
  EXPECT_TRUE(std::all_of(r.sizes.begin(), r.sizes.end(), [](int w) { return w == 48; }));
  ASSERT_EQ(ep.frames.size(), ep.steps.size() + 1);
  for (const Image& f : ep.frames) EXPECT_EQ(f.width, 224);
  EXPECT_THROW(MpcRunner(m.factory, m.options, m.episode, {{m.physics.get(), m.renderer.get()}}, nullptr, "mujoco"),
               ConfigError);
}

// Several lanes give the episode one lane gives, rendered images included.
TEST(Mpc, LanesChangeNothingButTheTime) {
  Mpc m;
  auto physics2 = m.physics_again();
  auto renderer2 = m.renderer_again();
  MpcRunner one = m.runner();
  MpcRunner two(m.factory, m.options, m.episode, {{m.physics.get(), m.renderer.get()}, {physics2.get(), renderer2.get()}},
                m.video.get(), "mujoco");
  auto oracle = m.scorer("oracle");
  Brightness brightness;
  for (Scorer* s : {static_cast<Scorer*>(oracle.get()), static_cast<Scorer*>(&brightness)}) {
    const MpcEpisode a = one.run("cup", 3, s), b = two.run("cup", 3, s);
    ASSERT_EQ(a.steps.size(), b.steps.size());
    for (size_t k = 0; k < a.steps.size(); ++k) {
      EXPECT_EQ(a.steps[k].chosen, b.steps[k].chosen);
      for (size_t i = 0; i < a.steps[k].candidates.size(); ++i) {
        EXPECT_EQ(a.steps[k].candidates[i].distance, b.steps[k].candidates[i].distance) << k << " " << i;
        EXPECT_EQ(a.steps[k].candidates[i].score, b.steps[k].candidates[i].score) << k << " " << i;
      }
    }
    EXPECT_EQ(a.frames.back().pixels, b.frames.back().pixels);
  }
}

}  // namespace
}  // namespace densereward

namespace densereward {
namespace {

TEST(Mpc, AStepWhoseCandidatesAllFailEndsTheEpisodeWithAReason) {
  Mpc m;
  m.options.action_time = 0.05;  // one frame per step: the candidates' frame index is odd
  PluginRegistry fixtures({DR_FIXTURE_SCORER_DIR});
  auto flaky = fixtures.create<Scorer>(fixtures.resolve("scorer", "flaky"), Params{});  // fails on odd frames
  MpcRunner runner = m.runner();
  const MpcEpisode ep = runner.run("can", 1, flaky.get());
  EXPECT_EQ(ep.failed_candidates, 28);
  ASSERT_EQ(ep.steps.size(), 1u);
  EXPECT_EQ(ep.steps[0].chosen, -1);
  EXPECT_EQ(ep.first_failure, "fixture: odd frame");
  EXPECT_EQ(ep.stopped, "every candidate of step 0 failed to score (first: fixture: odd frame)");
}

}  // namespace
}  // namespace densereward

namespace densereward {
namespace {

// A scorer of both cameras at 32 px with a 2-frame history, keeping every input it is given; it
// scores by the current exterior frame's brightness, so that its choices vary.
class AllInputs final : public Scorer {
 public:
  [[nodiscard]] int history_length() const override { return 2; }
  [[nodiscard]] double history_stride() const override { return 0.2; }
  [[nodiscard]] std::vector<std::string> cameras() const override { return {"exterior", "wrist"}; }
  [[nodiscard]] int preferred_image_size() const override { return 32; }
  Result<double> score(const ScoreInput&) override { return 0.5; }
  std::vector<Result<double>> score_batch(std::span<const ScoreInput> in) override {
    auto bytes = [](const ImageView& v) {
      return std::vector<std::uint8_t>(v.data, v.data + v.stride() * static_cast<size_t>(v.height));
    };
    std::vector<Result<double>> out;
    auto& step = inputs.emplace_back();
    for (const ScoreInput& s : in) {
      auto& stack = step.emplace_back();
      for (const ImageView& v : s.history) stack.push_back(bytes(v));
      stack.push_back(bytes(s.current));
      for (const CameraFrames& more : s.more) {
        for (const ImageView& v : more.history) stack.push_back(bytes(v));
        stack.push_back(bytes(more.current));
      }
      double sum = 0;
      for (std::uint8_t b : stack[2]) sum += b;
      out.emplace_back(sum / static_cast<double>(stack[2].size()) / 255.0);
    }
    return out;
  }
  std::vector<std::vector<std::vector<std::vector<std::uint8_t>>>> inputs;  // [step][candidate][frame]
};

// What `mpc --record-groups` keeps of a decision is what the scorer saw of it, candidate by
// candidate, with the labels, scores and choice of that step.
TEST(Mpc, RecordedGroupsHoldWhatTheScorerSaw) {
  Mpc m;
  m.options.record_cameras = {"exterior", "wrist"};
  m.options.record_size = 32;
  m.options.record_history = 2;
  m.options.record_stride = 0.2;
  MpcRunner runner = m.runner();
  AllInputs scorer;
  std::vector<CandidateGroup> groups;
  const MpcEpisode ep = runner.run("lemon", 2, &scorer, MpcBuiltin::kIdeal, [&](CandidateGroup&& g) { groups.push_back(std::move(g)); });
  ASSERT_EQ(groups.size(), ep.steps.size());
  ASSERT_EQ(scorer.inputs.size(), ep.steps.size());
  for (size_t k = 0; k < groups.size(); ++k) {
    const CandidateGroup& g = groups[k];
    EXPECT_EQ(g.task, "lemon");
    EXPECT_EQ(g.seed, 2u);
    EXPECT_EQ(g.step, static_cast<int>(k));
    EXPECT_EQ(g.chosen, ep.steps[k].chosen);
    ASSERT_EQ(g.frames.size(), 28u);
    for (size_t c = 0; c < 28; ++c) {
      EXPECT_FLOAT_EQ(g.labels[c], static_cast<float>(ep.steps[k].candidates[c].label));
      EXPECT_FLOAT_EQ(g.scores[c], static_cast<float>(ep.steps[k].candidates[c].score));
      ASSERT_EQ(g.frames[c].size(), 6u);
      for (size_t f = 0; f < 6; ++f) {
        EXPECT_EQ(g.frames[c][f].width, 32);
        EXPECT_EQ(g.frames[c][f].pixels, scorer.inputs[k][c][f]) << "step " << k << " candidate " << c << " frame " << f;
      }
      // Where the candidate's current exterior frame shows the lemon: its yellow pixels lie in the
      // recorded disc, whose centre is in the frame; the container is placed in view too.
      ASSERT_EQ(g.object_regions.at(c).size(), 2u);
      ASSERT_EQ(g.container_regions.at(c).size(), 2u);
      const ImageRegion& lemon = g.object_regions[c][0];
      ASSERT_TRUE(lemon.known() && g.container_regions[c][0].known());
      EXPECT_TRUE(lemon.x >= 0 && lemon.x < 32 && lemon.y >= 0 && lemon.y < 32 && lemon.radius > 0.5f)
          << lemon.x << "," << lemon.y << " r " << lemon.radius;
      const Image& current = g.frames[c][2];  // exterior: history 2, then the current frame
      int yellow = 0, outside = 0;
      for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
          const std::uint8_t* p = &current.pixels[(static_cast<size_t>(y) * 32 + static_cast<size_t>(x)) * 3];
          if (p[0] > 100 && p[1] > 80 && p[2] * 2 < p[1]) {
            ++yellow;
            outside += std::hypot(x + 0.5 - lemon.x, y + 0.5 - lemon.y) > lemon.radius + 1;
          }
        }
      EXPECT_GT(yellow, 0) << "step " << k << " candidate " << c;
      EXPECT_EQ(outside, 0) << "step " << k << " candidate " << c << ": yellow pixels outside the lemon's disc";
    }
  }
  // Without a scorer the recording's cameras are rendered; oracle_label picks the best label.
  groups.clear();
  const MpcEpisode oracle = runner.run("lemon", 2, nullptr, MpcBuiltin::kOracleLabel,
                                       [&](CandidateGroup&& g) { groups.push_back(std::move(g)); });
  ASSERT_EQ(groups.size(), oracle.steps.size());
  for (const CandidateGroup& g : groups) {
    EXPECT_EQ(g.labels[static_cast<size_t>(g.chosen)], *std::max_element(g.labels.begin(), g.labels.end()));
    EXPECT_EQ(g.frames[0].size(), 6u);
  }
  // A scorer that sees other frames than the recording keeps is refused up front.
  m.options.record_size = 48;
  MpcRunner other = m.runner();
  try {
    other.run("lemon", 2, &scorer, MpcBuiltin::kIdeal, [](CandidateGroup&&) {});
    ADD_FAILURE() << "a recording of other frames than the scorer's was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("the scorer sees cameras exterior+wrist, history 2, stride 0.2 s, 32 px; the "
                                         "recording keeps cameras exterior+wrist, history 2, stride 0.2 s, 48 px"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace densereward
