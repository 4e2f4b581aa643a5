// Converts YAML values to declared parameter values and back, with the checks of a ParamSpec.
#pragma once

#include <yaml-cpp/yaml.h>

#include <functional>
#include <string>

#include "densereward/params.h"

namespace densereward {

// Expected type and range of a spec in words: "double in [0.01, 100]", "one of: a, b".
std::string describe_expected(const ParamSpec& spec);

// Converts `node` to the spec's type and checks its range. On failure returns false and sets
// `why` (without location; the caller adds it).
bool to_param_value(const YAML::Node& node, const ParamSpec& spec, ParamValue& out,
                    std::string& why);

// The spec's default as a value; `why` is set when the plugin declared an unusable default.
bool default_param_value(const ParamSpec& spec, ParamValue& out, std::string& why);

// For printing the effective config.
YAML::Node param_value_to_yaml(const ParamValue& value);
std::string param_value_text(const ParamValue& value);

}  // namespace densereward
