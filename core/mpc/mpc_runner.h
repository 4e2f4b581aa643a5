// Reward-guided model-predictive control, the paper's protocol (its section 4.2, appendix C).
//
// Each decision step saves the full simulator state; each of 28 candidates (the 27 end-effector
// translations of {-d, 0, +d}^3 with the orientation fixed, and one zero-motion gripper toggle) is
// executed from that state through IK and joint control, rendered and scored (one batch call);
// the state is restored and the best candidate executed. The metric is d_min = min_t |p_ee - p_obj|.
// Without a scorer (the CLI's "ideal" row) it chooses by the true end-effector-object distance (the lower
// bound the metric allows).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/mpc/mpc_options.h"
#include "core/scene/world_factory.h"
#include "densereward/physics_backend.h"
#include "densereward/renderer.h"
#include "densereward/scorer.h"

namespace densereward {

struct Candidate {
  Vec3 delta = Vec3::Zero();  // TCP translation; zero with toggle for the gripper candidate
  bool toggle = false;
};
// The 28 candidates in a fixed order: the 27 translations (x fastest), then the toggle.
std::vector<Candidate> mpc_candidates(double d);

struct CandidateOutcome {
  double score = 0;      // scorer's value (or -distance for "ideal")
  bool scored = false;   // false when the scorer failed on it (skipped and counted)
  double distance = 0;   // true |p_ee - p_obj| after the candidate
  VecX arm;              // arm joints after the candidate (measured)
  double opening = 0;    // gripper opening after the candidate (measured)
  VecX commanded;        // the arm target it was driven to
  double commanded_opening = 0;
};

struct MpcStep {
  int chosen = -1;
  std::vector<CandidateOutcome> candidates;
  double distance = 0;  // after executing the chosen candidate
};

struct MpcEpisode {
  std::string task;
  std::uint64_t seed = 0;
  double start_distance = 0, d_min = 0;
  std::vector<MpcStep> steps;
  std::vector<Image> frames;  // the camera after every executed step (frame 0: the start)
  int failed_candidates = 0;
  std::string stopped;  // why the episode ended early ("all candidates failed"), empty otherwise
};

struct MpcTimes {
  double restore = 0, ik = 0, physics = 0, render = 0, scorer = 0;
  int decisions = 0;
};

class MpcRunner {
 public:
  // Throws ConfigError when the backend cannot save and restore state.
  MpcRunner(const WorldFactory& factory, const MpcOptions& options, PhysicsBackend& physics, Renderer& renderer,
            const std::string& physics_name);

  // One episode of `task` with `scorer`; nullptr chooses by the true distance ("ideal").
  MpcEpisode run(const std::string& task, std::uint64_t seed, Scorer* scorer);
  [[nodiscard]] const MpcTimes& times() const { return times_; }

 private:
  CandidateOutcome execute(const Candidate& c, const WorldSpec& world, int object_index);

  const WorldFactory& factory_;
  MpcOptions o_;
  PhysicsBackend& physics_;
  Renderer& renderer_;
  MpcTimes times_;
  VecX q_;             // commanded arm configuration
  double opening_ = 0.08;
};

}  // namespace densereward
