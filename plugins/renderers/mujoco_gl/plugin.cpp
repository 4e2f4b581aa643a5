#include "densereward/plugin.h"
#include "mujoco_renderer.h"

DENSEREWARD_PLUGIN("mujoco_gl", "0.1.0", densereward::MujocoRenderer)
