/* DenseReward plugin ABI: the one C entry point every plugin library exports.
 *
 * A plugin library (a shared object built with densereward_add_plugin()) exports exactly one
 * symbol, DENSEREWARD_PLUGIN_ENTRY_SYMBOL, a function returning a pointer to a DrPluginDescriptor
 * that lives for the whole process. The host reads the descriptor's first fields before anything
 * else and refuses the library, each with its own message, when:
 *   - the symbol is missing;
 *   - struct_size is smaller than the host's first published descriptor;
 *   - abi_major differs from the host's, or abi_minor is newer than the host's;
 *   - the toolchain tag differs (C++ objects cross the boundary after these checks, so the compiler
 *     family and the standard library's ABI must match);
 *   - two factories (in this or another library) share one name.
 * Only after these checks does the host look at the factory table. Plugin authors never fill these
 * structs by hand: DENSEREWARD_PLUGIN in <densereward/plugin.h> builds them.
 *
 * Every string is NUL-terminated UTF-8 owned by the plugin and valid for the process lifetime. The
 * host never unloads a library, so nothing here needs to outlive a dlclose.
 */
#ifndef DENSEREWARD_PLUGIN_ABI_H
#define DENSEREWARD_PLUGIN_ABI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Bump MAJOR for any incompatible change to these structs or to an interface's layout; bump MINOR
 * when something is only added. A host accepts a plugin whose minor is at most its own (an older
 * plugin lacks nothing the host needs) and refuses a newer minor (that plugin may rely on what this
 * host does not have). */
#define DENSEREWARD_ABI_MAJOR 2
#define DENSEREWARD_ABI_MINOR 0

#define DENSEREWARD_PLUGIN_ENTRY_SYMBOL "densereward_plugin_entry"
#define DENSEREWARD_PLUGIN_ENTRY densereward_plugin_entry

#define DR_STR2_(x) #x
#define DR_STR_(x) DR_STR2_(x)

/* The toolchain tag: compiler family and major version, the C++ standard library and its ABI
 * switch. Two libraries with the same tag can exchange std::string, std::vector and vtables. */
#if defined(__clang__)
#define DR_COMPILER_TAG_ "clang" DR_STR_(__clang_major__)
#elif defined(__GNUC__)
#define DR_COMPILER_TAG_ "gcc" DR_STR_(__GNUC__)
#else
#define DR_COMPILER_TAG_ "unknown-compiler"
#endif
#if defined(_LIBCPP_VERSION)
#define DR_STDLIB_TAG_ "libc++"
#elif defined(__GLIBCXX__)
#define DR_STDLIB_TAG_ "libstdc++-cxx11abi" DR_STR_(_GLIBCXX_USE_CXX11_ABI)
#elif defined(__cplusplus)
#define DR_STDLIB_TAG_ "unknown-stdlib"
#else
#define DR_STDLIB_TAG_ "c"
#endif
#define DENSEREWARD_TOOLCHAIN_TAG DR_COMPILER_TAG_ "/" DR_STDLIB_TAG_

/* Parameter types a factory can declare. */
typedef enum DrParamType {
  DR_PARAM_BOOL = 0,
  DR_PARAM_INT = 1,
  DR_PARAM_DOUBLE = 2,
  DR_PARAM_STRING = 3,
  DR_PARAM_CHOICE = 4,      /* a string restricted to `choices` */
  DR_PARAM_DOUBLE_LIST = 5, /* a list of numbers; `min`/`max` bound every element */
  DR_PARAM_STRING_LIST = 6
} DrParamType;

typedef struct DrParamDecl {
  const char* name;
  DrParamType type;
  const char* default_value; /* YAML text of the default ("0.8", "[0, 0, 1]", "RRTConnect") */
  int has_min;
  double min;
  int has_max;
  double max;
  const char* choices; /* '|'-separated, for DR_PARAM_CHOICE; NULL otherwise */
  const char* doc;     /* one line */
} DrParamDecl;

/* create(): build one instance from `params` (a `const densereward::Params*`). On failure return
 * NULL and write a message into error[0..error_size). Never throws. */
typedef void* (*DrCreateFn)(const void* params, char* error, size_t error_size);
typedef void (*DrDestroyFn)(void* instance);

typedef struct DrFactory {
  /* "physics", "renderer", "planner", "grasp", "failure_mode", "reward_curve", "scorer", "trainer" */
  const char* kind;
  const char* name; /* unique over all loaded libraries, e.g. "mujoco", "mountain" */
  uint32_t interface_version; /* the kind's interface version the plugin was built against */
  const char* doc;            /* one line */
  const DrParamDecl* params;
  size_t param_count;
  DrCreateFn create;
  DrDestroyFn destroy;
} DrFactory;

typedef struct DrPluginDescriptor {
  uint32_t struct_size; /* sizeof(DrPluginDescriptor) as the plugin saw it */
  uint32_t abi_major;
  uint32_t abi_minor;
  const char* library_name;
  const char* library_version;
  const char* toolchain; /* DENSEREWARD_TOOLCHAIN_TAG as the plugin was compiled */
  const DrFactory* factories;
  size_t factory_count;
} DrPluginDescriptor;

typedef const DrPluginDescriptor* (*DrPluginEntryFn)(void);

#ifdef __cplusplus
}
#endif

#endif /* DENSEREWARD_PLUGIN_ABI_H */
