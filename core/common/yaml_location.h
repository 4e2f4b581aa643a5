// "FILE:LINE:COL: " prefixes for messages about a YAML node (lines and columns from 1).
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

namespace densereward {

inline std::string yaml_location(const std::string& file, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  if (m.line < 0) return file + ": ";
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": ";
}

}  // namespace densereward
