// Physical failures from someone else's success: an imported demonstration (labelled by
// demo_labeller.h) branched at frame k into simulated failure episodes of its own scene.
//
// The demo's state at frame k is restored into the product's physics backend (episode_start.h):
// its table, object and container where the demo had them, its robot (read from the demo's model)
// at the frame's arm joints, the tracker as it stood after the frame. From there the product's
// episode runner carries on the pick-and-place with a failure mode's hooks, as it does in its own
// scenes: the grasp it goes for is the demo's own (where the demo's hand closed, in the object's
// frame), so the branch follows the demo until its failure mode acts (miss raises that grasp,
// collision drives the descent into the table, smooth adds joint noise, fall shakes the wrist while
// moving). The branch's record is frames 0..k of the demo and the simulated frames after them,
// labelled by the mode's reward curve and checked by its validate() like a generated episode.
//
// A branch starts where the demo has not touched anything yet: k must lie before the demo's first
// finger contact and before its hand first closes, with no robot contact in the scene, and the task
// must have a container (the runner's pick-and-place ends in one). Anything else is a ConfigError
// naming the demo and the frames.
#pragma once

#include <string>

#include "core/demos/demo_labeller.h"
#include "core/episode/episode_start.h"
#include "densereward/grasp_sampler.h"

namespace densereward {

// The frames a branch may start from: 0 .. last (inclusive), and the first frame at which the
// demo's hand closes (its grasp). ConfigError naming `what` when the demo never closes its hand, has
// no container, or touches something in its first frame.
struct BranchWindow {
  int last = -1;
  int close = -1;
};
BranchWindow branch_window(const LabelledDemo& demo, const std::string& what);
// Half-way through the window: the hand on its way, the object untouched.
int default_branch_frame(const BranchWindow& window);

// The state of frame `frame` as an episode's start, and `parent` (the demo's group in the dataset
// being written, "demo_3") as what it branches. ConfigError naming `what` when the frame lies
// outside the window.
EpisodeStart branch_start(const LabelledDemo& demo, int frame, const std::string& parent, double timestep,
                          const std::string& what);

// The demo's own grasp: the TCP where the hand closed, moved with the object from the closing frame
// to frame `frame` (the object is at rest in between, so it is where the hand closed).
class DemoGrasp final : public GraspSampler {
 public:
  DemoGrasp(const LabelledDemo& demo, const BranchWindow& window, int frame);
  Result<std::vector<GraspCandidate>> sample(const GraspRequest& request) override;
  [[nodiscard]] const Pose& pose() const { return grasp_.pose; }

 private:
  GraspCandidate grasp_;
};

}  // namespace densereward
