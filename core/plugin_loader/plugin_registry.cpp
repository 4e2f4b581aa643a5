#include "core/plugin_loader/plugin_registry.h"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>

#ifndef DENSEREWARD_INSTALL_PLUGIN_DIR
#define DENSEREWARD_INSTALL_PLUGIN_DIR ""
#endif
#ifndef DENSEREWARD_PLUGIN_SUBDIR
#define DENSEREWARD_PLUGIN_SUBDIR "lib/densereward/plugins"
#endif

namespace fs = std::filesystem;

namespace densereward {
namespace {

// The first descriptor layout this host can read (every field up to factory_count).
constexpr std::uint32_t kMinDescriptorSize = sizeof(DrPluginDescriptor);

std::string host_abi() {
  return std::to_string(DENSEREWARD_ABI_MAJOR) + "." + std::to_string(DENSEREWARD_ABI_MINOR);
}

std::string executable_dir() {
  std::array<char, 4096> buf{};
  ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n <= 0) return "";
  return fs::path(std::string(buf.data(), static_cast<size_t>(n))).parent_path().string();
}

// The directory of the core library itself: a front that is not our executable (Python's
// interpreter loading the bindings) finds the plugins beside the library it loaded.
std::string core_library_dir() {
  Dl_info info{};
  if (::dladdr(reinterpret_cast<const void*>(&executable_dir), &info) == 0 || info.dli_fname == nullptr) return "";
  std::error_code ec;
  const fs::path lib = fs::weakly_canonical(fs::path(info.dli_fname), ec);
  return ec ? "" : lib.parent_path().string();
}

std::vector<std::string> split_path_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ':'))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::vector<std::string> split_choices(const char* text) {
  std::vector<std::string> out;
  if (text == nullptr) return out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, '|')) out.push_back(item);
  return out;
}

bool is_shared_object(const fs::path& p) {
  const std::string name = p.filename().string();
  return name.size() > 3 && name.compare(name.size() - 3, 3, ".so") == 0;
}

}  // namespace

PluginRegistry::PluginRegistry(std::vector<std::string> search_dirs)
    : search_dirs_(std::move(search_dirs)) {}

std::vector<std::string> PluginRegistry::default_search_dirs(
    const std::vector<std::string>& cli_dirs) {
  std::vector<std::string> dirs;
  auto add = [&dirs](const std::string& d) {
    if (d.empty()) return;
    std::error_code ec;
    fs::path p = fs::absolute(d, ec);
    std::string s = (ec ? fs::path(d) : p.lexically_normal()).string();
    if (std::find(dirs.begin(), dirs.end(), s) == dirs.end()) dirs.push_back(s);
  };
  for (const auto& d : cli_dirs) add(d);
  if (const char* env = std::getenv("DENSEREWARD_PLUGIN_PATH"))
    for (const auto& d : split_path_list(env)) add(d);
  const std::string exe = executable_dir();
  if (!exe.empty()) add((fs::path(exe) / ".." / DENSEREWARD_PLUGIN_SUBDIR).string());
  const std::string lib = core_library_dir();  // <prefix>/lib
  if (!lib.empty()) add((fs::path(lib) / ".." / DENSEREWARD_PLUGIN_SUBDIR).string());
  add(DENSEREWARD_INSTALL_PLUGIN_DIR);
  return dirs;
}

const LoadedLibrary& PluginRegistry::load_library(const std::string& path_in) {
  std::error_code ec;
  const std::string path = fs::weakly_canonical(fs::absolute(path_in), ec).string();
  if (auto it = libraries_.find(path); it != libraries_.end()) return *it->second;
  if (!fs::exists(path)) throw PluginLoadError("plugin library '" + path + "' does not exist");

  ::dlerror();
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* err = ::dlerror();
    throw PluginLoadError("cannot load plugin library '" + path + "': " + (err ? err : "unknown"));
  }
  // From here on the handle is deliberately never closed, even on refusal: closing a library
  // whose initialisers ran is not always safe, and the process keeps at most a few such handles.
  ::dlerror();
  void* sym = ::dlsym(handle, DENSEREWARD_PLUGIN_ENTRY_SYMBOL);
  if (sym == nullptr) {
    const char* err = ::dlerror();
    throw PluginLoadError("'" + path + "' is not a DenseReward plugin: entry symbol '" +
                          DENSEREWARD_PLUGIN_ENTRY_SYMBOL + "' is missing (" +
                          (err ? err : "no such symbol") +
                          "); build it with DENSEREWARD_PLUGIN(...) from <densereward/plugin.h>");
  }
  auto entry = reinterpret_cast<DrPluginEntryFn>(sym);
  const DrPluginDescriptor* d = entry();
  if (d == nullptr)
    throw PluginLoadError("'" + path + "': the entry point returned no descriptor");
  if (d->struct_size < kMinDescriptorSize)
    throw PluginLoadError("'" + path + "': descriptor is " + std::to_string(d->struct_size) +
                          " bytes, smaller than the " + std::to_string(kMinDescriptorSize) +
                          " this host reads; it was not built with this SDK");
  if (d->abi_major != DENSEREWARD_ABI_MAJOR)
    throw PluginLoadError("'" + path + "' was built for plugin ABI " +
                          std::to_string(d->abi_major) + "." + std::to_string(d->abi_minor) +
                          " but this host speaks ABI " + host_abi() +
                          " (major versions differ); rebuild the plugin against this SDK");
  if (d->abi_minor > DENSEREWARD_ABI_MINOR)
    throw PluginLoadError("'" + path + "' needs plugin ABI " + std::to_string(d->abi_major) + "." +
                          std::to_string(d->abi_minor) + ", newer than this host's ABI " +
                          host_abi() + "; update DenseReward or rebuild the plugin");
  const std::string toolchain = d->toolchain ? d->toolchain : "";
  if (toolchain != DENSEREWARD_TOOLCHAIN_TAG)
    throw PluginLoadError("'" + path + "' was built with toolchain '" + toolchain +
                          "' but this host with '" + DENSEREWARD_TOOLCHAIN_TAG +
                          "'; C++ objects cannot cross between them: rebuild the plugin with the "
                          "same compiler and standard library");
  if (d->factory_count > 0 && d->factories == nullptr)
    throw PluginLoadError("'" + path + "': descriptor lists factories but has no table");

  auto lib = std::make_unique<LoadedLibrary>();
  lib->path = path;
  lib->name = d->library_name ? d->library_name : fs::path(path).stem().string();
  lib->version = d->library_version ? d->library_version : "";
  std::set<std::string> seen;
  for (size_t i = 0; i < d->factory_count; ++i) {
    const DrFactory& f = d->factories[i];
    if (f.kind == nullptr || f.name == nullptr || f.create == nullptr || f.destroy == nullptr)
      throw PluginLoadError("'" + path + "': factory #" + std::to_string(i) +
                            " lacks a kind, name, create or destroy function");
    if (!seen.insert(f.name).second)
      throw PluginLoadError("'" + path + "' registers the plugin name '" + std::string(f.name) +
                            "' twice");
    FactoryInfo info;
    info.kind = f.kind;
    info.name = f.name;
    info.doc = f.doc ? f.doc : "";
    info.interface_version = f.interface_version;
    info.create = f.create;
    info.destroy = f.destroy;
    info.library_path = path;
    info.library_name = lib->name;
    info.library_version = lib->version;
    for (size_t j = 0; j < f.param_count; ++j) {
      const DrParamDecl& p = f.params[j];
      ParamSpec s;
      s.name = p.name ? p.name : "";
      s.type = p.type;
      s.default_value = p.default_value ? p.default_value : "";
      if (p.has_min) s.min = p.min;
      if (p.has_max) s.max = p.max;
      s.choices = split_choices(p.choices);
      s.doc = p.doc ? p.doc : "";
      info.params.push_back(std::move(s));
    }
    lib->factories.push_back(std::move(info));
  }
  const LoadedLibrary& ref = *lib;
  libraries_.emplace(path, std::move(lib));
  for (const FactoryInfo& f : ref.factories) by_name_[f.name].push_back(&f);
  return ref;
}

void PluginRegistry::scan() {
  if (scanned_) return;
  scanned_ = true;
  for (const std::string& dir : search_dirs_) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir, ec))
      if (entry.is_regular_file() && is_shared_object(entry.path())) files.push_back(entry.path());
    std::sort(files.begin(), files.end());  // deterministic order
    for (const fs::path& f : files) {
      try {
        load_library(f.string());
      } catch (const PluginLoadError& e) {
        failures_.push_back({f.string(), e.what()});
      }
    }
  }
}

std::vector<const FactoryInfo*> PluginRegistry::named(const std::string& kind, const std::string& name) const {
  std::vector<const FactoryInfo*> out;
  if (auto it = by_name_.find(name); it != by_name_.end())
    for (const FactoryInfo* f : it->second)
      if (f->kind == kind) out.push_back(f);
  return out;
}

std::vector<const FactoryInfo*> PluginRegistry::others_named(const FactoryInfo& f) const {
  std::vector<const FactoryInfo*> out;
  for (const FactoryInfo* other : named(f.kind, f.name))
    if (other->library_path != f.library_path) out.push_back(other);
  return out;
}

std::vector<const FactoryInfo*> PluginRegistry::factories() const {
  std::vector<const FactoryInfo*> out;
  for (const auto& [path, lib] : libraries_)
    for (const FactoryInfo& f : lib->factories) out.push_back(&f);
  std::sort(out.begin(), out.end(), [](const FactoryInfo* a, const FactoryInfo* b) {
    return std::tie(a->kind, a->name, a->library_path) < std::tie(b->kind, b->name, b->library_path);
  });
  return out;
}

std::string PluginRegistry::available_names(const std::string& kind) const {
  std::ostringstream os;
  std::vector<std::string> same, other;
  for (const FactoryInfo* f : factories()) {
    if (f->kind == kind) same.push_back(f->name);
    else other.push_back(f->name + " (" + f->kind + ")");
  }
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s.empty() ? std::string("none") : s;
  };
  os << "available " << kind << " plugins: " << join(same);
  if (!other.empty()) os << "; other plugins: " << join(other);
  return os.str();
}

std::vector<std::string> PluginRegistry::candidate_paths(const std::string& library,
                                                         const std::string& base_dir) const {
  std::vector<std::string> out;
  fs::path lib(library);
  if (lib.is_absolute()) {
    out.push_back(lib.string());
    return out;
  }
  if (!base_dir.empty()) out.push_back((fs::path(base_dir) / lib).lexically_normal().string());
  for (const std::string& d : search_dirs_)
    out.push_back((fs::path(d) / lib).lexically_normal().string());
  return out;
}

const FactoryInfo& PluginRegistry::resolve(const std::string& kind, const std::string& name,
                                           const std::string& library,
                                           const std::string& base_dir, const std::string& slot) {
  const std::string where = slot.empty() ? std::string() : " (slot '" + slot + "')";
  const FactoryInfo* found = nullptr;
  if (!library.empty()) {
    const std::vector<std::string> tried = candidate_paths(library, base_dir);
    std::string path;
    for (const std::string& p : tried) {
      std::error_code ec;
      if (fs::is_regular_file(p, ec)) {
        path = p;
        break;
      }
    }
    if (path.empty()) {
      scan();
      std::ostringstream os;
      os << "plugin library '" << library << "' for plugin '" << name << "'" << where
         << " not found; tried:";
      for (const auto& p : tried) os << "\n  " << p;
      os << "\n" << available_names(kind);
      throw PluginLoadError(os.str());
    }
    const LoadedLibrary& lib = load_library(path);
    for (const FactoryInfo& f : lib.factories)
      if (f.name == name) found = &f;
    if (found == nullptr) {
      std::string names;
      for (const FactoryInfo& f : lib.factories) names += (names.empty() ? "" : ", ") + f.name;
      throw PluginLoadError("plugin library '" + lib.path + "' has no plugin named '" + name +
                            "'" + where + "; it provides: " + (names.empty() ? "none" : names));
    }
    scan();
    if (auto it = by_name_.find(name); it != by_name_.end())
      for (const FactoryInfo* other : it->second) {
        if (other->kind != found->kind || other->library_path == found->library_path) continue;
        const std::string w = "plugin '" + name + "'" + where + " is taken from '" + found->library_path +
                              "' (library:), which shadows the plugin of that name in '" + other->library_path + "'";
        if (std::find(warnings_.begin(), warnings_.end(), w) != warnings_.end()) continue;
        warnings_.push_back(w);
        std::cerr << "warning: " << w << "\n";
      }
  } else {
    if (named_first_ && !scanned_)
      for (const std::string& dir : search_dirs_) {
        const fs::path file = fs::path(dir) / ("densereward_" + name + ".so");
        std::error_code ec;
        if (!fs::is_regular_file(file, ec)) continue;
        const LoadedLibrary& lib = load_library(file.string());
        for (const FactoryInfo& f : lib.factories)
          if (f.name == name && f.kind == kind) return f;
      }
    scan();
    auto it = by_name_.find(name);
    if (it == by_name_.end() || it->second.empty()) {
      std::ostringstream os;
      os << "no plugin named '" << name << "'" << where << "; searched directories:";
      for (const auto& d : search_dirs_) os << "\n  " << d;
      os << "\n" << available_names(kind);
      for (const Failure& f : failures_) os << "\n(not loaded: " << f.message << ")";
      throw PluginLoadError(os.str());
    }
    if (it->second.size() > 1) {
      std::ostringstream os;
      os << "plugin name '" << name << "'" << where << " is registered by more than one library:";
      for (const FactoryInfo* f : it->second) os << "\n  " << f->library_path;
      os << "\nremove one, or name the one to use with 'library:' in the config";
      throw PluginLoadError(os.str());
    }
    found = it->second.front();
  }
  if (found->kind != kind)
    throw PluginLoadError("plugin '" + name + "'" + where + " is a " + found->kind +
                          " plugin, but this slot needs a " + kind + " plugin; " +
                          available_names(kind));
  return *found;
}

void PluginRegistry::check_interface(const FactoryInfo& f, const char* kind,
                                     std::uint32_t version) {
  if (f.kind != kind)
    throw PluginLoadError("plugin '" + f.name + "' is a " + f.kind + " plugin, not a " + kind +
                          " plugin");
  if (f.interface_version != version)
    throw PluginLoadError("plugin '" + f.name + "' (" + f.library_path + ") implements " + kind +
                          " interface version " + std::to_string(f.interface_version) +
                          " but this host needs version " + std::to_string(version) +
                          "; rebuild the plugin against this SDK");
}

void* PluginRegistry::create_raw(const FactoryInfo& f, const Params& params) {
  std::array<char, 2048> error{};
  void* object = f.create(&params, error.data(), error.size());
  if (object == nullptr) {
    std::string msg = error[0] ? error.data() : "no reason given";
    throw PluginLoadError("plugin '" + f.name + "' (" + f.library_path +
                          ") could not be created: " + msg);
  }
  return object;
}

void PluginRegistry::check_creatable(const FactoryInfo& f, const Params& params) {
  f.destroy(create_raw(f, params));
}

}  // namespace densereward
