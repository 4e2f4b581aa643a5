// Everything a plugin author needs, in one include.
#pragma once

#include "densereward/curve_math.h"
#include "densereward/episode.h"
#include "densereward/episode_checks.h"
#include "densereward/failure_mode.h"
#include "densereward/grasp_sampler.h"
#include "densereward/motion_planner.h"
#include "densereward/params.h"
#include "densereward/physics_backend.h"
#include "densereward/plugin.h"
#include "densereward/renderer.h"
#include "densereward/reward_curve.h"
#include "densereward/reward_trainer.h"
#include "densereward/scorer.h"
#include "densereward/status.h"
#include "densereward/types.h"
#include "densereward/world.h"
