// Declared parameters and the values a plugin receives.
//
// Every factory declares the configuration keys it accepts: name, type, default, an optional range
// (or the list of choices) and one line of documentation. The host checks a plugin's YAML block
// against these declarations before the plugin is created: an unknown key, a wrong type or a value
// out of range is reported to the user with the file and line, so a plugin never sees them. What
// the plugin receives is a Params object holding every declared key, with the defaults filled in
// for the keys the user left out. `densereward plugins describe NAME` prints the declarations.
//
// Declare parameters with the small builders below, from a static `declare_params()` function of
// your plugin class:
//
//   static densereward::ParamList declare_params() {
//     using namespace densereward;
//     return {param_double("half_life", 0.8, 0.01, 100.0, "seconds for the reward to halve"),
//             param_choice("side", "left", {"left", "right"}, "which side to approach from")};
//   }
#pragma once

#include <charconv>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "densereward/plugin_abi.h"

namespace densereward {

struct ParamSpec {
  std::string name;
  DrParamType type = DR_PARAM_DOUBLE;
  std::string default_value;  // YAML text
  std::optional<double> min;
  std::optional<double> max;
  std::vector<std::string> choices;
  std::string doc;
};
using ParamList = std::vector<ParamSpec>;

inline const char* param_type_name(DrParamType t) {
  switch (t) {
    case DR_PARAM_BOOL: return "bool";
    case DR_PARAM_INT: return "int";
    case DR_PARAM_DOUBLE: return "double";
    case DR_PARAM_STRING: return "string";
    case DR_PARAM_CHOICE: return "choice";
    case DR_PARAM_DOUBLE_LIST: return "list of double";
    case DR_PARAM_STRING_LIST: return "list of string";
  }
  return "unknown";
}

namespace detail {
// Shortest text that reads back as the same double ("0.05", not "0.050000000000000003").
inline std::string number_text(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}
}  // namespace detail

inline ParamSpec param_bool(std::string name, bool def, std::string doc) {
  return {std::move(name), DR_PARAM_BOOL, def ? "true" : "false", {}, {}, {}, std::move(doc)};
}
inline ParamSpec param_int(std::string name, std::int64_t def, std::optional<double> min,
                           std::optional<double> max, std::string doc) {
  return {std::move(name), DR_PARAM_INT, std::to_string(def), min, max, {}, std::move(doc)};
}
inline ParamSpec param_double(std::string name, double def, std::optional<double> min,
                              std::optional<double> max, std::string doc) {
  return {std::move(name), DR_PARAM_DOUBLE, detail::number_text(def), min, max, {}, std::move(doc)};
}
inline ParamSpec param_string(std::string name, std::string def, std::string doc) {
  return {std::move(name), DR_PARAM_STRING, std::move(def), {}, {}, {}, std::move(doc)};
}
inline ParamSpec param_choice(std::string name, std::string def, std::vector<std::string> choices,
                              std::string doc) {
  return {std::move(name), DR_PARAM_CHOICE, std::move(def), {}, {}, std::move(choices),
          std::move(doc)};
}
inline ParamSpec param_doubles(std::string name, const std::vector<double>& def,
                               std::optional<double> min, std::optional<double> max,
                               std::string doc) {
  std::string text = "[";
  for (size_t i = 0; i < def.size(); ++i) text += (i ? ", " : "") + detail::number_text(def[i]);
  text += "]";
  return {std::move(name), DR_PARAM_DOUBLE_LIST, text, min, max, {}, std::move(doc)};
}
inline ParamSpec param_strings(std::string name, const std::vector<std::string>& def,
                               std::string doc) {
  // Each element double-quoted, so that braces, commas and colons survive as text.
  std::string text = "[";
  for (size_t i = 0; i < def.size(); ++i) {
    text += i ? ", \"" : "\"";
    for (char c : def[i]) {
      if (c == '"' || c == '\\') text += '\\';
      text += c;
    }
    text += '"';
  }
  text += "]";
  return {std::move(name), DR_PARAM_STRING_LIST, text, {}, {}, {}, std::move(doc)};
}

using ParamValue = std::variant<bool, std::int64_t, double, std::string, std::vector<double>,
                                std::vector<std::string>>;

// The checked values of one plugin block. Getters throw std::invalid_argument for a key that was
// not declared or has another type: that is a bug in the plugin, and the factory wrapper reports it.
class Params {
 public:
  void set(const std::string& name, ParamValue value) { values_[name] = std::move(value); }
  [[nodiscard]] bool has(const std::string& name) const { return values_.count(name) != 0; }
  [[nodiscard]] const std::map<std::string, ParamValue>& values() const { return values_; }

  [[nodiscard]] bool get_bool(const std::string& name) const { return get<bool>(name); }
  [[nodiscard]] std::int64_t get_int(const std::string& name) const {
    return get<std::int64_t>(name);
  }
  [[nodiscard]] double get_double(const std::string& name) const {
    const ParamValue& v = find(name);
    if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
    return get<double>(name);
  }
  [[nodiscard]] const std::string& get_string(const std::string& name) const {
    return get<std::string>(name);
  }
  [[nodiscard]] const std::vector<double>& get_doubles(const std::string& name) const {
    return get<std::vector<double>>(name);
  }
  [[nodiscard]] const std::vector<std::string>& get_strings(const std::string& name) const {
    return get<std::vector<std::string>>(name);
  }

  // Directory of the config file this block came from, for resolving relative paths; empty when
  // the block did not come from a file.
  std::string base_dir;
  // Instance name given to this block in the config (the slot or `name:` key).
  std::string instance_name;

 private:
  const ParamValue& find(const std::string& name) const {
    auto it = values_.find(name);
    if (it == values_.end()) throw std::invalid_argument("parameter '" + name + "' was not declared");
    return it->second;
  }
  template <class T>
  const T& get(const std::string& name) const {
    const ParamValue& v = find(name);
    if (const T* p = std::get_if<T>(&v)) return *p;
    throw std::invalid_argument("parameter '" + name + "' has another type than requested");
  }
  std::map<std::string, ParamValue> values_;
};

}  // namespace densereward
