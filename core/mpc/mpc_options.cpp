#include "core/mpc/mpc_options.h"

namespace densereward {

ParamList mpc_params() {
  const MpcOptions d;
  return {param_int("episodes", d.episodes, 1, 100000, "episodes per task"),
          param_int("steps", d.steps, 1, 10000, "decision steps per episode"),
          param_double("d", d.d, 0.001, 0.5, "end-effector translation of a candidate per axis (m)"),
          param_strings("tasks", d.tasks, "target objects, one task each"),
          param_string("container", d.container, "the container on the table"),
          param_double("action_time", d.action_time, 0.02, 10.0, "how long each candidate runs (s)"),
          param_string("camera", d.camera, "camera whose image is scored"),
          param_int("workers", d.workers, 0, 256, "candidate rollouts run at once, a physics backend and renderer each (0: one per core)"),
          param_int("seed", static_cast<std::int64_t>(d.seed), 0, {}, "run seed (episode k of every task plays the scene of a seed hashed from (seed, k))"),
          param_strings("record_cameras", d.record_cameras, "--record-groups: the cameras whose frames are kept"),
          param_int("record_size", d.record_size, 16, 1024, "--record-groups: side of the kept frames (px)"),
          param_int("record_history", d.record_history, 0, 8, "--record-groups: history frames kept before the current one"),
          param_double("record_stride", d.record_stride, 0.001, 60.0, "--record-groups: seconds between history frames")};
}

MpcOptions mpc_options(const Params& s) {
  MpcOptions o;
  o.episodes = static_cast<int>(s.get_int("episodes"));
  o.steps = static_cast<int>(s.get_int("steps"));
  o.d = s.get_double("d");
  o.tasks = s.get_strings("tasks");
  o.container = s.get_string("container");
  o.action_time = s.get_double("action_time");
  o.camera = s.get_string("camera");
  o.workers = static_cast<int>(s.get_int("workers"));
  o.seed = static_cast<std::uint64_t>(s.get_int("seed"));
  o.record_cameras = s.get_strings("record_cameras");
  o.record_size = static_cast<int>(s.get_int("record_size"));
  o.record_history = static_cast<int>(s.get_int("record_history"));
  o.record_stride = s.get_double("record_stride");
  return o;
}

}  // namespace densereward
