// What the demonstration tests share: the folders the fixtures wrote (record_robosuite_demos.sh's
// recorded demos, fetch_robosuite_assets.sh's models) and the message of an expected ConfigError.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>

#include "core/common/errors.h"

namespace densereward::testing {

// The first line of a file a fixture wrote (a folder).
inline std::string fixture_line(const char* file) {
  std::ifstream in(file);
  std::string dir;
  std::getline(in, dir);
  if (dir.empty()) throw std::runtime_error(std::string("the fixture did not run: ") + file + " is empty");
  return dir;
}

// The folder holding lift/ and pickplacecan/, each with demo.hdf5 and reference.hdf5.
inline std::string demos_dir() { return fixture_line(DR_ROBOSUITE_DEMOS_FILE); }

// The message of the ConfigError `f` throws; a test failure (and "") when it throws none.
inline std::string config_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError";
  return "";
}

}  // namespace densereward::testing
