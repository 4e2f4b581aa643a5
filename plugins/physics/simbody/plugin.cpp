#include "densereward/plugin.h"
#include "simbody_backend.h"

DENSEREWARD_PLUGIN("simbody", "0.1.0", densereward::SimbodyBackend)
