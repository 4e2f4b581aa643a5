// Finds, checks and loads plugin libraries, and creates plugin instances from their factories.
//
// Search order for a plugin named in a config: the block's explicit `library:` path, then the
// directories of --plugin-path, then DENSEREWARD_PLUGIN_PATH (colon-separated), then the install
// directory. Libraries are opened with RTLD_NOW | RTLD_LOCAL and never closed while the process
// runs (their code may still be referenced by vtables and by objects a plugin handed out).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/common/errors.h"
#include "densereward/params.h"
#include "densereward/plugin_abi.h"

namespace densereward {

struct FactoryInfo {
  std::string kind;
  std::string name;
  std::string doc;
  std::uint32_t interface_version = 0;
  ParamList params;
  DrCreateFn create = nullptr;
  DrDestroyFn destroy = nullptr;
  std::string library_path;
  std::string library_name;
  std::string library_version;
};

struct LoadedLibrary {
  std::string path;  // as opened (absolute)
  std::string name, version;
  std::vector<FactoryInfo> factories;
};

// A plugin instance; destroyed by the library that created it.
template <class Interface>
using PluginPtr = std::unique_ptr<Interface, std::function<void(Interface*)>>;

class PluginRegistry {
 public:
  // `search_dirs` in priority order; see default_search_dirs().
  explicit PluginRegistry(std::vector<std::string> search_dirs);
  PluginRegistry(const PluginRegistry&) = delete;
  PluginRegistry& operator=(const PluginRegistry&) = delete;

  // --plugin-path dirs, then DENSEREWARD_PLUGIN_PATH, then the install directory (next to the
  // running executable, then next to the core library, then the configured install prefix).
  static std::vector<std::string> default_search_dirs(const std::vector<std::string>& cli_dirs);

  [[nodiscard]] const std::vector<std::string>& search_dirs() const { return search_dirs_; }

  // Opens and checks one library file; throws PluginLoadError naming the refusal. Loading the same
  // file twice returns the first load.
  const LoadedLibrary& load_library(const std::string& path);

  // Loads every shared object in the search directories (once). Libraries that fail are recorded
  // in failures(), not thrown, so one broken file does not hide the others.
  void scan();

  struct Failure {
    std::string path;
    std::string message;
  };
  [[nodiscard]] const std::vector<Failure>& failures() const { return failures_; }
  // What resolve() warned of, each once (and on stderr): a plugin selected by 'library:' that
  // shadows one of the same kind and name found in the search directories.
  [[nodiscard]] const std::vector<std::string>& warnings() const { return warnings_; }

  // The factories of `f`'s kind and name that other libraries register (found by scan() or loaded).
  [[nodiscard]] std::vector<const FactoryInfo*> others_named(const FactoryInfo& f) const;
  // The factories of a kind and name, from any library.
  [[nodiscard]] std::vector<const FactoryInfo*> named(const std::string& kind, const std::string& name) const;

  // Every factory found by scan() and by explicit loads, sorted by kind then name.
  [[nodiscard]] std::vector<const FactoryInfo*> factories() const;

  // Resolves a plugin for a slot of `kind`. With `library` non-empty, only that library is
  // consulted (an absolute path, a path relative to `base_dir`, or a file name searched in the
  // search directories). Throws PluginLoadError: not found (with every path tried and the names
  // available), registered by two libraries, or of another kind than the slot needs.
  const FactoryInfo& resolve(const std::string& kind, const std::string& name,
                             const std::string& library = "", const std::string& base_dir = "",
                             const std::string& slot = "");

  // With `on`, resolve() by name first tries the file named after the plugin, densereward_<name>.so,
  // in the search directories, and loads every library only when none provides it. For a process
  // that holds native libraries of its own: Python with pip's torch cannot also hold the libtorch
  // the learned plugin links, so the bindings load only the libraries a config uses. The price: a
  // name that two libraries register is not detected while no scan has run.
  void set_named_first(bool on) { named_first_ = on; }

  // Creates an instance; Interface must match the factory's kind and interface version.
  template <class Interface>
  PluginPtr<Interface> create(const FactoryInfo& factory, const Params& params) const {
    check_interface(factory, Interface::kKind, Interface::kInterfaceVersion);
    void* raw = create_raw(factory, params);
    DrDestroyFn destroy = factory.destroy;
    return PluginPtr<Interface>(static_cast<Interface*>(raw),
                                [destroy](Interface* p) { destroy(static_cast<void*>(p)); });
  }

  // Creates and destroys one instance, to check what only a constructor can judge; throws
  // PluginLoadError with the plugin's reason.
  static void check_creatable(const FactoryInfo& factory, const Params& params);

 private:
  static void check_interface(const FactoryInfo& f, const char* kind, std::uint32_t version);
  static void* create_raw(const FactoryInfo& f, const Params& params);
  [[nodiscard]] std::string available_names(const std::string& kind) const;
  [[nodiscard]] std::vector<std::string> candidate_paths(const std::string& library,
                                                         const std::string& base_dir) const;

  std::vector<std::string> search_dirs_;
  bool scanned_ = false;
  bool named_first_ = false;
  std::map<std::string, std::unique_ptr<LoadedLibrary>> libraries_;  // by absolute path
  // name -> libraries (paths) that register it
  std::map<std::string, std::vector<const FactoryInfo*>> by_name_;
  std::vector<Failure> failures_;
  std::vector<std::string> warnings_;
};

}  // namespace densereward
