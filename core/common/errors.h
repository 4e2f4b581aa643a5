// Errors the core raises for the person running the tool; the CLI maps them to exit codes.
#pragma once

#include <stdexcept>
#include <string>

namespace densereward {

// A problem with what the user asked for: a config file, a key, a flag, a plugin name. Exit 2.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A plugin library the loader refuses (not found, wrong ABI, ...). Raised while resolving a
// config, so it is a user-side problem too: exit 2.
class PluginLoadError : public ConfigError {
 public:
  using ConfigError::ConfigError;
};

// A failure while running (an engine error, a write error). Exit 1.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace densereward
