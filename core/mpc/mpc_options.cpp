#include "core/mpc/mpc_options.h"

namespace densereward {

const OptionTable<MpcOptions>& mpc_table() {
  using O = MpcOptions;
  static const OptionTable<O> table =
      OptionTable<O>("mpc", "model-predictive control with a scorer (the paper's section 4.2)")
          .integer("episodes", &O::episodes, 1, 100000, "episodes per task")
          .integer("steps", &O::steps, 1, 10000, "decision steps per episode")
          .number("d", &O::d, 0.001, 0.5, "end-effector translation of a candidate per axis (m)")
          .texts("tasks", &O::tasks, "target objects, one task each")
          .text("container", &O::container, "the container on the table")
          .number("action_time", &O::action_time, 0.02, 10.0, "how long each candidate runs (s)")
          .text("camera", &O::camera, "camera whose image is scored")
          .integer("workers", &O::workers, 0, 256,
                   "candidate rollouts run at once, a physics backend and renderer each (0: one per core)")
          .integer("seed", &O::seed, 0, {},
                   "run seed (episode k of every task plays the scene of a seed hashed from (seed, k))")
          .texts("record_cameras", &O::record_cameras, "--record-groups: the cameras whose frames are kept")
          .integer("record_size", &O::record_size, 16, 1024, "--record-groups: side of the kept frames (px)")
          .integer("record_history", &O::record_history, 0, 8,
                   "--record-groups: history frames kept before the current one")
          .number("record_stride", &O::record_stride, 0.001, 60.0, "--record-groups: seconds between history frames");
  return table;
}

ParamList mpc_params() { return mpc_table().params(); }
MpcOptions mpc_options(const Params& section) { return mpc_table().read(section); }

}  // namespace densereward
