#include "bullet_backend.h"
#include "densereward/plugin.h"

DENSEREWARD_PLUGIN("bullet", "0.1.0", densereward::BulletBackend)
