#include "core/config/param_values.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace densereward {
namespace {

std::string number(double v) { return detail::number_text(v); }

std::string range_text(const ParamSpec& s) {
  if (s.min && s.max) return " in [" + number(*s.min) + ", " + number(*s.max) + "]";
  if (s.min) return " >= " + number(*s.min);
  if (s.max) return " <= " + number(*s.max);
  return "";
}

bool parse_double(const std::string& text, double& out) {
  if (text.empty()) return false;
  const char* begin = text.c_str();
  char* end = nullptr;
  out = std::strtod(begin, &end);
  if (end == begin || *end != '\0') {
    // YAML spellings of special floats.
    if (text == ".inf" || text == ".Inf" || text == "+.inf") out = HUGE_VAL;
    else if (text == "-.inf" || text == "-.Inf") out = -HUGE_VAL;
    else return false;
  }
  return std::isfinite(out);  // a key takes a number; infinity and NaN are no setting any key means
}

bool parse_int(const std::string& text, std::int64_t& out) {
  if (text.empty()) return false;
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  long long v = std::strtoll(begin, &end, 10);
  if (end == begin || *end != '\0' || errno == ERANGE) return false;
  out = v;
  return true;
}

bool in_range(const ParamSpec& s, double v) {
  return (!s.min || v >= *s.min) && (!s.max || v <= *s.max);
}

// A scalar written in quotes ("20", 'true'): yaml-cpp gives it the non-specific tag "!". A number
// or a flag must be written bare; quoted, it is a string.
bool quoted(const YAML::Node& n) { return n.IsScalar() && n.Tag() == "!"; }

std::string node_text(const YAML::Node& n) {
  if (quoted(n)) return "the string \"" + n.Scalar() + "\" (a number or a flag is written without quotes)";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "nothing";
}

}  // namespace

std::string describe_expected(const ParamSpec& s) {
  switch (s.type) {
    case DR_PARAM_CHOICE: {
      std::string c;
      for (const auto& x : s.choices) c += (c.empty() ? "" : ", ") + x;
      return "one of: " + c;
    }
    case DR_PARAM_DOUBLE_LIST: {
      std::string r = range_text(s);
      return "list of numbers" + (r.empty() ? "" : " each" + r);
    }
    default: return std::string(param_type_name(s.type)) + range_text(s);
  }
}

bool to_param_value(const YAML::Node& node, const ParamSpec& s, ParamValue& out,
                    std::string& why) {
  auto fail = [&](const std::string& got) {
    why = "expected " + describe_expected(s) + ", got " + got;
    return false;
  };
  switch (s.type) {
    case DR_PARAM_BOOL: {
      if (!node.IsScalar() || quoted(node)) return fail(node_text(node));
      const std::string& t = node.Scalar();
      if (t == "true" || t == "True" || t == "TRUE" || t == "yes" || t == "on") out = true;
      else if (t == "false" || t == "False" || t == "FALSE" || t == "no" || t == "off") out = false;
      else return fail(node_text(node));
      return true;
    }
    case DR_PARAM_INT: {
      std::int64_t v = 0;
      if (!node.IsScalar() || quoted(node) || !parse_int(node.Scalar(), v)) return fail(node_text(node));
      if (!in_range(s, static_cast<double>(v))) return fail(node_text(node));
      out = v;
      return true;
    }
    case DR_PARAM_DOUBLE: {
      double v = 0;
      if (!node.IsScalar() || quoted(node) || !parse_double(node.Scalar(), v)) return fail(node_text(node));
      if (!in_range(s, v)) return fail(node_text(node));
      out = v;
      return true;
    }
    case DR_PARAM_STRING: {
      if (!node.IsScalar()) return fail(node_text(node));
      out = node.Scalar();
      return true;
    }
    case DR_PARAM_CHOICE: {
      if (!node.IsScalar()) return fail(node_text(node));
      for (const auto& c : s.choices)
        if (c == node.Scalar()) {
          out = c;
          return true;
        }
      return fail(node_text(node));
    }
    case DR_PARAM_DOUBLE_LIST: {
      if (!node.IsSequence()) return fail(node_text(node));
      std::vector<double> v;
      for (size_t i = 0; i < node.size(); ++i) {
        double x = 0;
        if (!node[i].IsScalar() || quoted(node[i]) || !parse_double(node[i].Scalar(), x) || !in_range(s, x))
          return fail("element " + std::to_string(i) + " = " + node_text(node[i]));
        v.push_back(x);
      }
      out = std::move(v);
      return true;
    }
    case DR_PARAM_STRING_LIST: {
      if (!node.IsSequence()) return fail(node_text(node));
      std::vector<std::string> v;
      for (size_t i = 0; i < node.size(); ++i) {
        if (!node[i].IsScalar()) return fail("element " + std::to_string(i) + " = " +
                                             node_text(node[i]));
        v.push_back(node[i].Scalar());
      }
      out = std::move(v);
      return true;
    }
  }
  why = "unknown parameter type";
  return false;
}

bool default_param_value(const ParamSpec& spec, ParamValue& out, std::string& why) {
  try {
    YAML::Node n = YAML::Load(spec.default_value);
    if (spec.type == DR_PARAM_STRING && (n.IsNull() || spec.default_value.empty())) {
      out = spec.default_value;
      return true;
    }
    return to_param_value(n, spec, out, why);
  } catch (const YAML::Exception& e) {
    why = std::string("default is not valid YAML: ") + e.what();
    return false;
  }
}

YAML::Node param_value_to_yaml(const ParamValue& value) {
  YAML::Node n;
  std::visit(
      [&n](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, bool>) n = v;
        else if constexpr (std::is_same_v<T, std::int64_t>) n = v;
        else if constexpr (std::is_same_v<T, double>) n = detail::number_text(v);
        else if constexpr (std::is_same_v<T, std::string>) n = v;
        else {
          n = YAML::Node(YAML::NodeType::Sequence);
          for (const auto& x : v) {
            if constexpr (std::is_same_v<T, std::vector<double>>) n.push_back(detail::number_text(x));
            else n.push_back(x);
          }
          n.SetStyle(YAML::EmitterStyle::Flow);
        }
      },
      value);
  return n;
}

std::string param_value_text(const ParamValue& value) {
  YAML::Emitter e;
  e << param_value_to_yaml(value);
  return e.c_str();
}

}  // namespace densereward
