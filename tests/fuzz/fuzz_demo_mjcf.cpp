// A demonstration's model_file (robosuite's MJCF, as a file from elsewhere holds it) turned into
// MuJoCo 2.2's (tinyxml2, the MuJoCo 3 attributes, the asset paths): a ConfigError naming the demo,
// or MJCF text; never a crash or another exception. MuJoCo's own compiler is left out: its
// robustness is MuJoCo's.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/common/errors.h"
#include "core/demos/robosuite_demos.h"

using namespace densereward;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    (void)mjcf_for_mujoco22(xml, {"/nonexistent/assets"}, "demo_1");
  } catch (const ConfigError&) {
  }
  return 0;
}
