// Tab-separated lines, the format of the pipes between `generate`'s supervisor and its worker
// processes and between `verify` and its shard checkers.
#pragma once

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

namespace densereward {

// `s` with newlines and tabs made spaces, so it fits in one field of one line.
inline std::string one_field(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\t', ' ');
  return s;
}

inline std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string f; std::getline(in, f, '\t');) out.push_back(f);
  if (!line.empty() && line.back() == '\t') out.emplace_back();
  return out;
}

}  // namespace densereward
