// OptionTable: an options struct described once. Each field has its config key, the member it
// fills, a range or choices and one line of documentation; its default is the struct's own
// initialiser. From the one table come the section's declared keys (params(): what the config
// loader checks a section against and `config show` prints), the reader of a checked section
// (read()) and the options as JSON (json(): what a run records of them). A section's owner (the
// part of the core that reads it: episode/episode_options.cpp, mpc/mpc_options.cpp, ...) declares
// its table beside its struct, so that a key, its default and its meaning are written in one place.
//
//   const OptionTable<MpcOptions>& mpc_table() {
//     static const auto t = OptionTable<MpcOptions>("mpc", "model-predictive control with a scorer")
//         .integer("steps", &MpcOptions::steps, 1, 10000, "decision steps per episode")
//         .number("d", &MpcOptions::d, 0.001, 0.5, "end-effector translation of a candidate per axis (m)");
//     return t;
//   }
//
// A field is a member pointer or a function returning a reference to the member (for a member of a
// member: `[](EpisodeOptions& o) -> double& { return o.plausibility.max_speed; }`).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/common/errors.h"
#include "core/common/json.h"
#include "densereward/params.h"

namespace densereward {

template <class Options>
class OptionTable {
 public:
  using Range = std::optional<double>;

  OptionTable(std::string section, std::string doc) : section_(std::move(section)), doc_(std::move(doc)) {}

  template <class F>
  OptionTable& number(std::string key, F field, Range lo, Range hi, std::string doc) {
    return add<double>(key, field, [=](const double& d) { return param_double(key, d, lo, hi, doc); },
                       [key](const Params& s, const std::string&) { return s.get_double(key); });
  }
  // An int or std::uint64_t member.
  template <class F>
  OptionTable& integer(std::string key, F field, Range lo, Range hi, std::string doc) {
    using T = std::remove_reference_t<std::invoke_result_t<F, Options&>>;
    return add<T>(key, field, [=](const T& d) { return param_int(key, static_cast<std::int64_t>(d), lo, hi, doc); },
                  [key](const Params& s, const std::string&) { return static_cast<T>(s.get_int(key)); });
  }
  template <class F>
  OptionTable& flag(std::string key, F field, std::string doc) {
    return add<bool>(key, field, [=](const bool& d) { return param_bool(key, d, doc); },
                     [key](const Params& s, const std::string&) { return s.get_bool(key); });
  }
  template <class F>
  OptionTable& text(std::string key, F field, std::string doc) {
    return add<std::string>(key, field, [=](const std::string& d) { return param_string(key, d, doc); },
                            [key](const Params& s, const std::string&) { return s.get_string(key); });
  }
  template <class F>
  OptionTable& choice(std::string key, F field, std::vector<std::string> choices, std::string doc) {
    return add<std::string>(key, field, [=](const std::string& d) { return param_choice(key, d, choices, doc); },
                            [key](const Params& s, const std::string&) { return s.get_string(key); });
  }
  template <class F>
  OptionTable& texts(std::string key, F field, std::string doc) {
    return add<std::vector<std::string>>(
        key, field, [=](const std::vector<std::string>& d) { return param_strings(key, d, doc); },
        [key](const Params& s, const std::string&) { return s.get_strings(key); });
  }
  template <class F>
  OptionTable& numbers(std::string key, F field, Range lo, Range hi, std::string doc) {
    return add<std::vector<double>>(
        key, field, [=](const std::vector<double>& d) { return param_doubles(key, d, lo, hi, doc); },
        [key](const Params& s, const std::string&) { return s.get_doubles(key); });
  }
  // An Eigen vector member (Vector2d, Vector3d) written as a list of that many numbers; with
  // `ordered`, a [low, high] pair given high to low is refused.
  template <class F>
  OptionTable& vector(std::string key, F field, Range lo, Range hi, std::string doc, bool ordered = false) {
    using V = std::remove_reference_t<std::invoke_result_t<F, Options&>>;
    return add<V>(
        key, field, [=](const V& d) { return param_doubles(key, std::vector<double>(d.data(), d.data() + d.size()), lo, hi, doc); },
        [=](const Params& s, const std::string& section) {
          const std::string where = section + "." + key;
          const std::vector<double>& v = s.get_doubles(key);
          if (static_cast<long>(v.size()) != V::SizeAtCompileTime)
            throw ConfigError(where + " needs " + std::to_string(V::SizeAtCompileTime) + " numbers, got " +
                              std::to_string(v.size()));
          V out;
          for (long i = 0; i < out.size(); ++i) out[i] = v[static_cast<size_t>(i)];
          if (ordered && out[0] > out[1])
            throw ConfigError(where + ": [" + std::to_string(out[0]) + ", " + std::to_string(out[1]) +
                              "] is given high to low (write [low, high])");
          return out;
        });
  }
  // A rule across fields, checked after reading (ConfigError naming the section's key).
  OptionTable& check(std::function<void(const Options&)> rule) {
    checks_.push_back(std::move(rule));
    return *this;
  }

  [[nodiscard]] const std::string& section() const { return section_; }
  [[nodiscard]] const std::string& doc() const { return doc_; }

  // The section's keys, their defaults from Options{}.
  [[nodiscard]] ParamList params() const {
    Options defaults;
    ParamList out;
    for (const Field& f : fields_) out.push_back(f.spec(defaults));
    return out;
  }
  // The options of a checked section (every declared key present, as the config loader leaves it);
  // messages name the section as `where` ("cameras.1") when given.
  [[nodiscard]] Options read(const Params& section, const std::string& where = "") const {
    Options o;
    for (const Field& f : fields_) f.read(section, o, where.empty() ? section_ : where);
    for (const auto& rule : checks_) rule(o);
    return o;
  }
  [[nodiscard]] Json json(const Options& options) const {
    Options o = options;
    Json out = Json::object();
    for (const Field& f : fields_) f.write(o, out);
    return out;
  }

 private:
  struct Field {
    std::function<ParamSpec(Options&)> spec;
    std::function<void(const Params&, Options&, const std::string&)> read;
    std::function<void(Options&, Json&)> write;
  };

  template <class T, class F, class Spec, class Read>
  OptionTable& add(const std::string& key, F field, Spec spec, Read read) {
    fields_.push_back(Field{[=](Options& o) { return spec(std::invoke(field, o)); },
                            [=](const Params& s, Options& o, const std::string& where) { std::invoke(field, o) = read(s, where); },
                            [=](Options& o, Json& j) { j[key] = json_value(std::invoke(field, o)); }});
    return *this;
  }
  template <class T>
  static Json json_value(const T& v) {
    if constexpr (std::is_base_of_v<Eigen::MatrixBase<T>, T>) return Json(std::vector<double>(v.data(), v.data() + v.size()));
    else return Json(v);
  }

  std::string section_, doc_;
  std::vector<Field> fields_;
  std::vector<std::function<void(const Options&)>> checks_;
};

}  // namespace densereward
