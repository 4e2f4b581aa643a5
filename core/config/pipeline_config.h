// The pipeline YAML: parsing, `--set` overrides, checking against the schema and against each
// plugin's declared parameters, defaults, and the effective config.
//
// Every error is a ConfigError whose text starts with the place it comes from: "FILE:LINE:COL:"
// for a key in a file (lines and columns from 1), or "--set KEY=VALUE:" for an override.
#pragma once

#include <yaml-cpp/yaml.h>

#include <map>
#include <string>
#include <vector>

#include "core/scene/world_config.h"
#include "core/plugin_loader/plugin_registry.h"
#include "densereward/params.h"

namespace densereward {

inline constexpr int kSchemaVersion = 1;

// One `--set a.b=c` on the command line.
struct Override {
  std::string path;   // "modes.0.curve.half_life"
  std::string value;  // YAML text
  [[nodiscard]] std::string text() const { return path + "=" + value; }
};
// Parses "a.b=c"; throws ConfigError for text without '=' or with an empty key.
Override parse_override(const std::string& text);

// One block of the config, checked and with defaults filled: a plugin block (physics, a mode, a
// curve) or a core section (robot, scene, a camera), which has no plugin and only `extras`.
struct ConfigBlock {
  std::string key;     // its key in the schema: "physics", "modes", "curve"
  std::string slot;    // where it sits: "physics", "modes[1]", "modes[1].curve"
  std::string plugin;  // plugin name; empty for a core section
  std::string library; // `library:` as written, empty when found by name
  const FactoryInfo* factory = nullptr;  // null for a core section
  Params params;
  Params extras;  // slot-level keys (a mode's `weight`), or all the keys of a core section
  std::vector<ConfigBlock> children;         // nested plugin blocks such as a mode's `curve`
  // Where each key given in the config came from: "FILE:LINE:COL: " or "--set KEY=VALUE: ".
  std::map<std::string, std::string> where;
  [[nodiscard]] const ConfigBlock* child(const std::string& key) const;
  // What the block's output is labelled with: its `name:` when it has one, its plugin's name
  // otherwise (a mode's episodes record it as their failure_mode, mask/<label> lists them).
  [[nodiscard]] std::string label() const { return params.instance_name != slot ? params.instance_name : plugin; }
};

// What a slot of the schema accepts.
struct SlotSpec {
  std::string key;   // "physics", "modes", "curve", "robot"
  std::string kind;  // plugin kind it takes; empty for a core section (no plugin)
  bool list = false; // a list of blocks (modes, cameras) rather than one
  std::string doc;
  ParamList extras;  // slot-level keys besides plugin/library/name; a core section's keys
  std::vector<SlotSpec> children;
  bool default_present = false;  // a core section filled with defaults when the file omits it
};

// The top-level slots of schema version 1 (checked with check_slots when first made).
const std::vector<SlotSpec>& pipeline_slots();
// Refuses a schema in which two owners declare one section, or one section a key twice (the
// sections' owners declare them independently): ConfigError naming both.
void check_slots(const std::vector<SlotSpec>& slots);

class PipelineConfig {
 public:
  // Reads `path`, applies `overrides`, resolves every plugin through `registry` and checks every
  // block. Throws ConfigError.
  static PipelineConfig load(const std::string& path, const std::vector<Override>& overrides,
                             PluginRegistry& registry);
  // The same from YAML text (`name` stands for the file in messages).
  static PipelineConfig parse(const std::string& text, const std::string& name,
                              const std::string& base_dir, const std::vector<Override>& overrides,
                              PluginRegistry& registry);

  // One block of slot `key` built from `overrides` alone (`key.plugin=NAME`, `key.KEY=VALUE`, as
  // `--scorer NAME --set scorer.KEY=VALUE` give them) and checked like a block of a file; `name`
  // stands for the file in messages, relative paths start at `base_dir`. Throws ConfigError.
  static ConfigBlock block(const std::string& key, const std::vector<Override>& overrides, const std::string& name,
                           const std::string& base_dir, PluginRegistry& registry);

  [[nodiscard]] const std::string& source() const { return source_; }
  [[nodiscard]] const std::string& base_dir() const { return base_dir_; }

  [[nodiscard]] const ConfigBlock* slot(const std::string& key) const;
  // A core section; present whenever its spec has default_present.
  [[nodiscard]] const std::vector<ConfigBlock>& slot_list(const std::string& key) const;
  // The block of a slot a command needs; ConfigError naming the file and the slot when absent.
  [[nodiscard]] const ConfigBlock& require(const std::string& key) const;
  // The robot, scene, cameras and physics sections, for WorldFactory.
  [[nodiscard]] WorldConfig world() const;

  // Every plugin block, nested ones included, in config order (core sections left out).
  [[nodiscard]] std::vector<const ConfigBlock*> plugin_blocks() const;

  // The config with every default filled in, as YAML text; and a stable digest of it.
  [[nodiscard]] std::string effective_yaml() const;
  [[nodiscard]] std::string digest() const;

 private:
  std::string source_, base_dir_;
  std::map<std::string, ConfigBlock> slots_;
  std::map<std::string, std::vector<ConfigBlock>> lists_;
  std::vector<std::string> order_;  // top-level keys in schema order
};

}  // namespace densereward
