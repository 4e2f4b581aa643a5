// EpisodeRunner: one pick-and-place episode from a seed, end to end.
//
// seed -> scene -> physics build -> multi-view RGB-D of the target -> grasp candidates ->
// IK + plan for the first feasible candidate -> six segments (approach, descend, close, lift,
// transport, release; optional return) executed by joint control while frames are rendered ->
// phases and events measured from simulation state -> progress -> reward curve -> validity.
//
// The failure mode's hooks are called at their points: on_episode_start, on_grasp_selected,
// on_plan_request per segment, on_control per command, on_event per detected event (a kReplan
// answer replans the rest of the episode from the current state).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/episode/episode_options.h"
#include "core/episode/episode_result.h"
#include "core/episode/episode_start.h"
#include "core/scene/world_factory.h"
#include "densereward/failure_mode.h"
#include "densereward/grasp_sampler.h"
#include "densereward/motion_planner.h"
#include "densereward/physics_backend.h"
#include "densereward/renderer.h"
#include "densereward/reward_curve.h"

namespace densereward {

struct EpisodePlugins {
  PhysicsBackend* physics = nullptr;
  Renderer* renderer = nullptr;
  GraspSampler* grasp = nullptr;
  MotionPlanner* planner = nullptr;
  FailureMode* mode = nullptr;
  RewardCurve* curve = nullptr;  // the mode's curve (its default or the config's choice)
};

class EpisodeRunner {
 public:
  EpisodeRunner(const WorldFactory& factory, EpisodeOptions options)
      : factory_(factory), o_(options) {}

  // Runs one attempt. Never throws for what the episode itself can cause (no grasp, no plan,
  // physics blow-up): those come back as a rejected result with a reason. With `from`, the episode
  // begins from that state (an imported demonstration's frame: episode_start.h) and its record
  // from that state's frames; the seed then draws only the failure mode's randomness and plans.
  EpisodeResult run(std::uint64_t seed, const std::string& mode_name, EpisodePlugins& plugins,
                    const EpisodeStart* from = nullptr) const;

 private:
  const WorldFactory& factory_;
  EpisodeOptions o_;
};

}  // namespace densereward
