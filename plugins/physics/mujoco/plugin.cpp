#include "densereward/plugin.h"
#include "mujoco_backend.h"

DENSEREWARD_PLUGIN("mujoco", "0.1.0", densereward::MujocoBackend)
