// Reward-guided model-predictive control, the paper's protocol (its section 4.2, appendix C).
//
// Each decision step saves the whole state of the arm session (core/episode/arm_session.h: the
// simulator's, the tracker's, the commanded arm); each of the 28 candidate actions
// (densereward/arm_action.h: the 27 end-effector translations of {-d, 0, +d}^3 with the orientation
// fixed, and one zero-motion gripper toggle) is executed from that state, as an action of the
// exploration source or the RL environment is, rendered and scored (one batch call); the state is
// restored and the best candidate executed. The metric is d_min = min_t |p_ee - p_obj|.
//
// What a scorer sees is what it saw in training: frames of its cameras at its input size, its
// history picked by time (densereward/history.h) from a timeline recorded at the dataset frame
// rate (episode.frame_hz): the executed past, then the candidate's own motion. Every candidate
// carries the label the dataset would give its state: the same EpisodeTracker fed the same
// contacts (ContactProbe) along the executed past and the candidate's motion, the progress as it
// is (the `follow` curve). Candidates are rolled out on several lanes (a physics backend and a
// renderer each) at once.
//
// With a GroupSink each decision's candidates are handed over, each with the frames a scorer of the
// recording's shape (mpc.record_*) sees of it and its label: `mpc --record-groups` writes them for
// the ranking loss (candidate_groups.h, RewardTrainer::add_group).
//
// Without a scorer a built-in chooses: "ideal" by the true end-effector-object distance (the
// lower bound the metric allows), "oracle_label" by the candidate's label, "oracle_distance" by
// 1 - d/d0 (the first release's oracle).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/episode/task_outcome.h"
#include "core/dataset/candidate_groups.h"
#include "core/episode/arm_session.h"
#include "core/episode/episode_options.h"
#include "core/mpc/mpc_options.h"
#include "core/scene/world_factory.h"
#include "densereward/arm_action.h"
#include "densereward/physics_backend.h"
#include "densereward/renderer.h"
#include "densereward/scorer.h"

namespace densereward {

// How a step chooses when there is no scorer.
enum class MpcBuiltin { kIdeal, kOracleLabel, kOracleDistance };
// "ideal", "oracle_label", "oracle_distance"; nullopt for any other name (a scorer plugin).
std::optional<MpcBuiltin> mpc_builtin(const std::string& name);

// Which of `tied` candidates sharing the best score a decision takes: uniform over them, from a
// hash of the scene's seed and the step, so a run is repeatable and a constant scorer moves at random.
int break_tie(std::uint64_t scene_seed, int step, int tied);

struct CandidateOutcome {
  double score = 0;      // the scorer's value (or the built-in's)
  bool scored = false;   // false when the scorer failed on it (skipped and counted)
  double distance = 0;   // true |p_ee - p_obj| after the candidate
  double label = 0;      // the dataset's label of the state after the candidate
  VecX arm;              // arm joints after the candidate (measured)
  double opening = 0;    // gripper opening after the candidate (measured)
  VecX commanded;        // the arm target it was driven to
  double commanded_opening = 0;
};

struct MpcStep {
  int chosen = -1;
  int tied = 0;  // candidates that shared the best score (one of them chosen at random, seeded by scene and step)
  std::vector<CandidateOutcome> candidates;
  double distance = 0;  // after executing the chosen candidate
  double label = 0;     // the label after executing it
  // The scored candidates' scores: the best minus the worst, and their standard deviation.
  double spread = 0, score_sd = 0;
  // The Spearman correlation of the scored candidates' scores with their labels (ties averaged):
  // 1 when the scorer orders them as the labels do; NaN when either is constant (nothing to order).
  double rank_correlation = 0;
};

struct MpcEpisode {
  std::string task;
  std::uint64_t seed = 0;
  double start_distance = 0, d_min = 0;
  std::vector<MpcStep> steps;
  std::vector<Image> frames;  // the video camera after every executed step (frame 0: the start)
  int failed_candidates = 0;
  std::string first_failure;  // the scorer's reason for the first candidate it failed on
  std::string stopped;  // why the episode ended early ("all candidates failed"), empty otherwise
  TaskOutcome outcome;  // what the executed steps achieved (contact, grasp, lift, placed)
};

struct MpcTimes {
  // Summed over lanes (CPU seconds, roughly).
  double restore = 0, ik = 0, physics = 0, render = 0, labelling = 0;
  // Wall seconds: rolling the candidates out (all lanes), executing the chosen one, the scorer.
  double rollout_wall = 0, execute_wall = 0, scorer = 0;
  int decisions = 0;
};

// Receives each decision's candidates (task, instruction, seed, step, chosen, labels, distances,
// scores and frames filled in; chooser and episode are the caller's to set).
using GroupSink = std::function<void(CandidateGroup&&)>;

// The frames a recording keeps (mpc.record_*).
GroupShape record_shape(const MpcOptions& options);

// One rollout worker: a physics backend and a renderer of their own.
struct MpcLane {
  PhysicsBackend* physics = nullptr;
  Renderer* renderer = nullptr;
};

class MpcRunner {
 public:
  // `video` draws the video camera (mpc.camera at its configured size) after every executed
  // step; the lanes' renderers draw only the scored cameras, at the scorer's size, so they
  // tessellate for that size (mujoco_gl's `slices`). Throws ConfigError when there is no lane or
  // video renderer, or a backend cannot save and restore state.
  MpcRunner(const WorldFactory& factory, const MpcOptions& options, const EpisodeOptions& episode,
            std::vector<MpcLane> lanes, Renderer* video, const std::string& physics_name);
  ~MpcRunner();

  // One episode of `task` with `scorer`; without one, `builtin` chooses. With `groups`, every
  // decision's candidates go to it, their frames picked as record_shape(options) says. Throws
  // ConfigError when the scorer needs a camera the config lacks, or sees other frames than a
  // recording keeps.
  MpcEpisode run(const std::string& task, std::uint64_t seed, Scorer* scorer, MpcBuiltin builtin = MpcBuiltin::kIdeal,
                 const GroupSink& groups = {});
  [[nodiscard]] const MpcTimes& times() const { return times_; }
  [[nodiscard]] int lanes() const { return static_cast<int>(lanes_.size()); }

 private:
  struct Episode;
  struct Rollout;
  // The named steps of run(): the episode's scene on every lane and its scored cameras; one
  // decision's rollouts, scores and choice; the chosen candidate executed.
  void open(Episode& e, Scorer* scorer, bool recording);
  std::vector<Rollout> roll_out(Episode& e, const ArmSession::Snapshot& from);
  void score(Episode& e, int step, const std::vector<Rollout>& rolled, Scorer* scorer, MpcBuiltin builtin, MpcStep& s,
             MpcEpisode& ep);
  CandidateGroup group_of(const Episode& e, const std::vector<Rollout>& rolled, const MpcStep& s, int step) const;
  void execute(Episode& e, const ArmSession::Snapshot& from, MpcStep& s, MpcEpisode& ep);
  // Frame `index` of the decision's extended timeline as candidate `own` sees it on view v: the
  // executed past, then its own motion.
  static const Image& frame_at(const Episode& e, const Rollout& own, int v, size_t index);

  const WorldFactory& factory_;
  MpcOptions o_;
  EpisodeOptions episode_;
  std::vector<MpcLane> lanes_;
  Renderer* video_;
  MpcTimes times_;
};

}  // namespace densereward
