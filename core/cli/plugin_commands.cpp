#include <algorithm>
#include <iomanip>
#include <iostream>

#include "core/cli/commands.h"
#include "core/config/param_values.h"
#include "core/plugin_loader/plugin_registry.h"

namespace densereward::cli {

int plugins_list(Context& ctx) {
  PluginRegistry& registry = ctx.registry();
  registry.scan();
  const auto factories = registry.factories();
  size_t wn = 4, wk = 4, wl = 7;
  for (const FactoryInfo* f : factories) {
    wn = std::max(wn, f->name.size());
    wk = std::max(wk, f->kind.size());
    wl = std::max(wl, f->library_name.size() + 1 + f->library_version.size());
  }
  std::cout << std::left << std::setw(static_cast<int>(wn) + 2) << "NAME"
            << std::setw(static_cast<int>(wk) + 2) << "KIND" << std::setw(static_cast<int>(wl) + 2)
            << "LIBRARY" << "DESCRIPTION\n";
  for (const FactoryInfo* f : factories)
    std::cout << std::setw(static_cast<int>(wn) + 2) << f->name
              << std::setw(static_cast<int>(wk) + 2) << f->kind
              << std::setw(static_cast<int>(wl) + 2) << (f->library_name + "@" + f->library_version)
              << f->doc << "\n";
  if (factories.empty()) std::cout << "(no plugins found)\n";
  std::cout << "\nsearch path:\n";
  for (const std::string& d : registry.search_dirs()) std::cout << "  " << d << "\n";
  if (!registry.failures().empty()) {
    std::cout << "\nlibraries that were not loaded:\n";
    for (const auto& f : registry.failures()) std::cout << "  " << f.message << "\n";
  }
  return 0;
}

int plugins_describe(Context& ctx, const std::string& name) {
  PluginRegistry& registry = ctx.registry();
  registry.scan();
  std::vector<const FactoryInfo*> matches;
  for (const FactoryInfo* f : registry.factories())
    if (f->name == name) matches.push_back(f);
  if (matches.empty()) {
    std::cerr << "error: no plugin named '" << name
              << "'; run 'densereward plugins list' to see the available ones\n";
    return 2;
  }
  for (const FactoryInfo* f : matches) {
    std::cout << f->name << " (" << f->kind << " plugin, interface v" << f->interface_version
              << ")\n  " << f->doc << "\n  library: " << f->library_name << " "
              << f->library_version << "\n  file: " << f->library_path << "\n";
    if (f->params.empty()) {
      std::cout << "  parameters: none\n";
      continue;
    }
    std::cout << "  parameters:\n";
    for (const ParamSpec& p : f->params)
      std::cout << "    " << p.name << ": " << describe_expected(p) << ", default "
                << (p.default_value.empty() ? "\"\"" : p.default_value) << "\n      " << p.doc
                << "\n";
  }
  if (matches.size() > 1)
    std::cout << "warning: '" << name << "' is registered by " << matches.size()
              << " libraries; configs must name one with 'library:'\n";
  return 0;
}

}  // namespace densereward::cli
