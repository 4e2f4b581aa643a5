// Numbers as text for what a plugin writes for a program or a person: MJCF and URDF attributes,
// error messages. `significant` digits in the shortest of fixed or exponent notation (printf's
// %g); 9 digits keep every float a physics engine holds exact.
#pragma once

#include <cstdio>
#include <string>

namespace densereward {

inline std::string number_text(double v, int significant = 9) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.*g", significant, v);
  return buf;
}

}  // namespace densereward
