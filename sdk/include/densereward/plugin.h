// Writing a plugin library: one macro registers every class the library provides.
//
// A plugin class derives from one plugin interface (PhysicsBackend, Renderer, MotionPlanner, GraspSampler,
// FailureMode, RewardCurve, Scorer, RewardTrainer), names it as `Interface`, and provides:
//
//   class MountainCurve final : public densereward::RewardCurve {
//    public:
//     using Interface = densereward::RewardCurve;
//     static constexpr const char* kName = "mountain";        // unique over all plugins
//     static constexpr const char* kDoc = "rise to the failure event, then decay";
//     static densereward::ParamList declare_params();          // may return {}
//     explicit MountainCurve(const densereward::Params& p);    // may throw on bad combinations
//     ...
//   };
//
//   DENSEREWARD_PLUGIN("curves", "1.0.0", MonotonicCurve, MountainCurve)
//
// DENSEREWARD_PLUGIN defines the library's single C entry point. The table it returns is built in
// function-local static storage the first time the host asks for it: nothing runs when the library
// is merely loaded, so two libraries can never collide through static initialisers. A constructor
// that throws becomes an error value with the exception's text; the object is destroyed through the
// interface's virtual destructor by the library that created it.
#pragma once

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "densereward/params.h"
#include "densereward/plugin_abi.h"

#define DENSEREWARD_EXPORT __attribute__((visibility("default")))

namespace densereward::detail {

inline void write_error(char* buffer, size_t size, const std::string& text) {
  if (buffer == nullptr || size == 0) return;
  std::snprintf(buffer, size, "%s", text.c_str());
}

struct FactoryEntry {
  std::string kind, name, doc;
  uint32_t interface_version = 0;
  ParamList specs;
  DrCreateFn create = nullptr;
  DrDestroyFn destroy = nullptr;
};

template <class Impl>
FactoryEntry make_factory_entry() {
  using Interface = typename Impl::Interface;
  FactoryEntry e;
  e.kind = Interface::kKind;
  e.interface_version = Interface::kInterfaceVersion;
  e.name = Impl::kName;
  e.doc = Impl::kDoc;
  e.specs = Impl::declare_params();
  e.create = [](const void* params, char* error, size_t error_size) -> void* {
    try {
      Interface* object = new Impl(*static_cast<const Params*>(params));
      return static_cast<void*>(object);
    } catch (const std::exception& ex) {
      write_error(error, error_size, ex.what());
    } catch (...) {
      write_error(error, error_size, "constructor threw a non-standard exception");
    }
    return nullptr;
  };
  e.destroy = [](void* object) { delete static_cast<Interface*>(object); };
  return e;
}

// Owns the strings and C arrays the descriptor points into.
class LibraryTable {
 public:
  LibraryTable(const char* library_name, const char* library_version,
               std::vector<FactoryEntry> entries)
      : library_name_(library_name), library_version_(library_version),
        entries_(std::move(entries)) {
    decls_.resize(entries_.size());
    choices_.resize(entries_.size());
    for (size_t i = 0; i < entries_.size(); ++i) {
      const FactoryEntry& e = entries_[i];
      choices_[i].resize(e.specs.size());
      for (size_t j = 0; j < e.specs.size(); ++j) {
        const ParamSpec& s = e.specs[j];
        std::string& joined = choices_[i][j];
        for (size_t k = 0; k < s.choices.size(); ++k) joined += (k ? "|" : "") + s.choices[k];
        DrParamDecl d{};
        d.name = s.name.c_str();
        d.type = s.type;
        d.default_value = s.default_value.c_str();
        d.has_min = s.min.has_value();
        d.min = s.min.value_or(0.0);
        d.has_max = s.max.has_value();
        d.max = s.max.value_or(0.0);
        d.choices = s.type == DR_PARAM_CHOICE ? joined.c_str() : nullptr;
        d.doc = s.doc.c_str();
        decls_[i].push_back(d);
      }
    }
    for (size_t i = 0; i < entries_.size(); ++i) {
      const FactoryEntry& e = entries_[i];
      DrFactory f{};
      f.kind = e.kind.c_str();
      f.name = e.name.c_str();
      f.interface_version = e.interface_version;
      f.doc = e.doc.c_str();
      f.params = decls_[i].data();
      f.param_count = decls_[i].size();
      f.create = e.create;
      f.destroy = e.destroy;
      factories_.push_back(f);
    }
    descriptor_.struct_size = sizeof(DrPluginDescriptor);
    descriptor_.abi_major = DENSEREWARD_ABI_MAJOR;
    descriptor_.abi_minor = DENSEREWARD_ABI_MINOR;
    descriptor_.library_name = library_name_.c_str();
    descriptor_.library_version = library_version_.c_str();
    descriptor_.toolchain = DENSEREWARD_TOOLCHAIN_TAG;
    descriptor_.factories = factories_.data();
    descriptor_.factory_count = factories_.size();
  }
  LibraryTable(const LibraryTable&) = delete;
  LibraryTable& operator=(const LibraryTable&) = delete;

  [[nodiscard]] const DrPluginDescriptor* descriptor() const { return &descriptor_; }

 private:
  std::string library_name_, library_version_;
  std::vector<FactoryEntry> entries_;
  std::vector<std::vector<std::string>> choices_;
  std::vector<std::vector<DrParamDecl>> decls_;
  std::vector<DrFactory> factories_;
  DrPluginDescriptor descriptor_{};
};

}  // namespace densereward::detail

#define DENSEREWARD_PLUGIN(LIBRARY_NAME, LIBRARY_VERSION, ...)                             \
  extern "C" DENSEREWARD_EXPORT const DrPluginDescriptor* DENSEREWARD_PLUGIN_ENTRY(void) { \
    static const ::densereward::detail::LibraryTable table(                               \
        LIBRARY_NAME, LIBRARY_VERSION,                                                    \
        ::densereward::detail::make_factories<__VA_ARGS__>());                            \
    return table.descriptor();                                                            \
  }

namespace densereward::detail {
template <class... Impl>
std::vector<FactoryEntry> make_factories() {
  return {make_factory_entry<Impl>()...};
}
}  // namespace densereward::detail
