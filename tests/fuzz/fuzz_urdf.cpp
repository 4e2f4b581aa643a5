// The robot loader (urdfdom + the pipeline's checks) on an arbitrary URDF file: a ConfigError
// naming the file, link or joint, or a robot; never a crash or another exception.
#include <cstddef>
#include <cstdint>

#include "core/common/errors.h"
#include "core/robot/robot_loader.h"
#include "fuzz_util.h"

using namespace densereward;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  RobotOptions o;
  o.urdf = fuzz::write_input("robot.urdf", data, size);
  o.ee_link = "tool";
  o.finger_joints = {"finger"};
  try {
    (void)load_robot(o);
  } catch (const ConfigError&) {
  }
  return 0;
}
