// Loads a shipped plugin the way the CLI does and creates it with its declared defaults,
// overriding some values.
#pragma once

#include <gtest/gtest.h>

#include "core/config/param_values.h"
#include "core/plugin_loader/plugin_registry.h"

namespace densereward::testing {

inline PluginRegistry& shipped_plugins() {
  static PluginRegistry registry({DR_PLUGIN_DIR});
  return registry;
}

template <class Interface>
PluginPtr<Interface> make_plugin(const std::string& name,
                                 const std::map<std::string, ParamValue>& values = {}) {
  const FactoryInfo& f = shipped_plugins().resolve(Interface::kKind, name);
  Params p;
  for (const ParamSpec& s : f.params) {
    ParamValue v;
    std::string why;
    if (!default_param_value(s, v, why)) ADD_FAILURE() << name << "." << s.name << ": " << why;
    p.set(s.name, v);
  }
  for (const auto& [k, v] : values) p.set(k, v);
  return shipped_plugins().create<Interface>(f, p);
}

}  // namespace densereward::testing
