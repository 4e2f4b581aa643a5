#include "core/config/pipeline_config.h"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "core/common/seed_hash.h"
#include "core/common/yaml_location.h"
#include "core/config/param_values.h"
#include "core/episode/episode_options.h"
#include "core/mpc/mpc_options.h"
#include "core/rl/rl_env_options.h"
#include "core/scene/appearance.h"
#include "core/scene/scene_sampler.h"
#include "core/training/ablation_options.h"
#include "densereward/failure_mode.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

const char* const kReservedKeys[] = {"plugin", "library", "name"};

// Levenshtein distance, for "did you mean" hints; keys are short, so the quadratic table is fine
// and no library is worth pulling in for it.
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& x : items) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string suggestion(const std::string& key, const std::vector<std::string>& valid) {
  std::string best;
  size_t best_d = 3;  // only close matches
  for (const auto& v : valid) {
    size_t d = edit_distance(key, v);
    if (d < best_d) {
      best_d = d;
      best = v;
    }
  }
  return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> out;
  std::stringstream ss(path);
  std::string seg;
  while (std::getline(ss, seg, '.')) out.push_back(seg);
  return out;
}

bool parse_index(const std::string& seg, size_t& index) {
  if (seg.empty() || !std::all_of(seg.begin(), seg.end(), ::isdigit)) return false;
  index = std::stoul(seg);
  return true;
}

// Knows where a node came from: a line of the file or a --set.
class Locator {
 public:
  Locator(std::string file, const std::vector<Override>& overrides)
      : file_(std::move(file)), overrides_(overrides) {}

  [[nodiscard]] std::string at(const YAML::Node& node, const std::string& path) const {
    for (const Override& o : overrides_)
      if (path == o.path || path.rfind(o.path + ".", 0) == 0) return "--set " + o.text() + ": ";
    return yaml_location(file_, node);
  }
  [[nodiscard]] const std::string& file() const { return file_; }

 private:
  std::string file_;
  const std::vector<Override>& overrides_;
};

[[noreturn]] void fail(const Locator& loc, const YAML::Node& node, const std::string& path,
                       const std::string& message) {
  throw ConfigError(loc.at(node, path) + message);
}

std::string child_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

// Map entries in file order, refusing duplicate keys (yaml-cpp keeps them silently).
struct Entry {
  std::string key;
  YAML::Node key_node;  // for messages about the key itself
  YAML::Node value;
};
std::vector<Entry> map_entries(const YAML::Node& map, const std::string& path, const Locator& loc) {
  std::vector<Entry> out;
  std::map<std::string, int> first_line;
  for (auto it = map.begin(); it != map.end(); ++it) {
    const YAML::Node key = it->first;
    if (!key.IsScalar()) fail(loc, key, path, "keys must be plain names");
    const std::string k = key.Scalar();
    if (auto f = first_line.find(k); f != first_line.end())
      fail(loc, key, child_path(path, k),
           "duplicate key '" + k + "' (first given at line " + std::to_string(f->second) + ")");
    first_line[k] = key.Mark().line + 1;
    out.push_back({k, key, it->second});
  }
  return out;
}

void apply_override(YAML::Node& root, const Override& o) {
  const std::string where = "--set " + o.text() + ": ";
  YAML::Node value;
  try {
    value = YAML::Load(o.value);
  } catch (const YAML::Exception& e) {
    throw ConfigError(where + "value is not valid YAML: " + e.msg);
  }
  const std::vector<std::string> segs = split_path(o.path);
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  YAML::Node cur;
  cur.reset(root);
  for (size_t i = 0; i < segs.size(); ++i) {
    const std::string& seg = segs[i];
    if (seg.empty()) throw ConfigError(where + "empty key segment in '" + o.path + "'");
    const bool last = i + 1 == segs.size();
    if (cur.IsSequence()) {
      size_t idx = 0;
      if (!parse_index(seg, idx))
        throw ConfigError(where + "'" + seg + "' must be a list index (0.." +
                          std::to_string(cur.size() ? cur.size() - 1 : 0) + ")");
      if (idx > cur.size() || (!last && idx == cur.size()))
        throw ConfigError(where + "index " + seg + " is out of range: the list has " +
                          std::to_string(cur.size()) + " entries");
      if (last) {
        if (idx == cur.size()) cur.push_back(value);
        else cur[idx] = value;
        return;
      }
      YAML::Node next = cur[idx];
      cur.reset(next);
    } else if (cur.IsMap() || cur.IsNull()) {
      if (last) {
        cur[seg] = value;
        return;
      }
      if (!cur[seg] || cur[seg].IsNull() || cur[seg].IsScalar()) {
        if (cur[seg] && cur[seg].IsScalar())
          throw ConfigError(where + "'" + seg + "' holds a value, not a mapping");
        cur[seg] = YAML::Node(YAML::NodeType::Map);
      }
      YAML::Node next = cur[seg];
      cur.reset(next);
    } else {
      throw ConfigError(where + "cannot descend into a value at '" + seg + "'");
    }
  }
}

// The modes' labels (ConfigBlock::label) are what their episodes record: no two blocks may share
// one, a plugin taken from a `library:` that another library also registers must be named apart
// from it, and a `name:` may not be another failure mode plugin's name.
void check_mode_labels(const std::vector<ConfigBlock>& blocks, const YAML::Node& list, const Locator& loc,
                       const PluginRegistry& registry) {
  for (size_t i = 0; i < blocks.size(); ++i) {
    const ConfigBlock& b = blocks[i];
    const std::string path = "modes." + std::to_string(i);
    const std::string label = b.label();
    for (size_t j = 0; j < i; ++j)
      if (blocks[j].label() == label)
        fail(loc, list[i], path,
             "modes[" + std::to_string(j) + "] and modes[" + std::to_string(i) + "] are both labelled '" + label +
                 "': a dataset never mixes two modes under one label; give one of them a 'name:' of its own");
    if (label == b.plugin) {
      const std::vector<const FactoryInfo*> others = registry.others_named(*b.factory);
      if (!others.empty())
        fail(loc, list[i], path,
             "plugin '" + b.plugin + "' from '" + b.factory->library_path + "' has the name of the failure mode in '" +
                 others.front()->library_path + "'; its episodes would be labelled as that mode's: give this block "
                 "a 'name:' of its own (e.g. name: " + b.plugin + "_custom)");
      continue;
    }
    for (const FactoryInfo* f : registry.named(FailureMode::kKind, label))
      if (f != b.factory)
        fail(loc, list[i], path,
             "name '" + label + "' is the name of the failure mode in '" + f->library_path + "'; the episodes of '" +
                 b.plugin + "' would be labelled as that mode's: choose another name");
  }
}

class Checker {
 public:
  Checker(const Locator& loc, PluginRegistry& registry, std::string base_dir)
      : loc_(loc), registry_(registry), base_dir_(std::move(base_dir)) {}

  ConfigBlock block(const YAML::Node& node, const SlotSpec& spec, const std::string& slot,
                    const std::string& path) {
    if (spec.kind.empty()) return section(node, spec, slot, path);
    ConfigBlock b;
    b.key = spec.key;
    b.slot = slot;
    std::vector<Entry> entries;
    YAML::Node plugin_node;
    bool have_plugin = false;
    if (node.IsScalar()) {  // shorthand: `physics: mujoco`
      plugin_node.reset(node);
      have_plugin = true;
      b.plugin = node.Scalar();
    } else if (node.IsMap()) {
      entries = map_entries(node, path, loc_);
      for (const Entry& e : entries)
        if (e.key == "plugin") {
          plugin_node.reset(e.value);
          have_plugin = true;
        }
      if (!have_plugin) fail(loc_, node, path, "'" + slot + "' needs a 'plugin:' key naming a " +
                                                   spec.kind + " plugin");
      if (!plugin_node.IsScalar() || plugin_node.Scalar().empty())
        fail(loc_, plugin_node, child_path(path, "plugin"), "'plugin' must be a plugin name");
      b.plugin = plugin_node.Scalar();
    } else {
      fail(loc_, node, path,
           "'" + slot + "' must be a mapping such as { plugin: NAME } or a plugin name");
    }
    YAML::Node library_node;
    for (const auto& [k, kn, v] : entries) {
      if (k == "library") {
        if (!v.IsScalar()) fail(loc_, v, child_path(path, k), "'library' must be a file path");
        b.library = v.Scalar();
        library_node = v;
      } else if (k == "name") {
        if (!v.IsScalar()) fail(loc_, v, child_path(path, k), "'name' must be a plain name");
        b.params.instance_name = v.Scalar();
      }
    }
    try {
      b.factory = &registry_.resolve(spec.kind, b.plugin, b.library, base_dir_, slot);
    } catch (const PluginLoadError& e) {
      // Blamed on what chose the library: its `library:` (a line, or the --set that gave it) when set.
      if (!b.library.empty()) fail(loc_, library_node, child_path(path, "library"), e.what());
      fail(loc_, plugin_node, child_path(path, "plugin"), e.what());
    }
    if (b.params.instance_name.empty()) b.params.instance_name = slot;
    b.params.base_dir = base_dir_;
    for (const ParamSpec& p : b.factory->params)
      if (std::find(std::begin(kReservedKeys), std::end(kReservedKeys), p.name) !=
              std::end(kReservedKeys) ||
          find_spec(spec.extras, p.name) || find_child(spec, p.name))
        fail(loc_, plugin_node, child_path(path, "plugin"),
             "plugin '" + b.plugin + "' (" + b.factory->library_path + ") declares a parameter '" +
                 p.name + "', a key that the '" + spec.key +
                 "' slot reserves for itself; the plugin must rename it");

    std::vector<std::string> valid(std::begin(kReservedKeys), std::end(kReservedKeys));
    for (const auto& e : spec.extras) valid.push_back(e.name);
    for (const auto& c : spec.children) valid.push_back(c.key);
    for (const auto& p : b.factory->params) valid.push_back(p.name);

    std::set<std::string> given;
    for (const auto& [k, key_node, v] : entries) {
      const std::string kp = child_path(path, k);
      if (std::find(std::begin(kReservedKeys), std::end(kReservedKeys), k) !=
          std::end(kReservedKeys))
        continue;
      given.insert(k);
      b.where[k] = loc_.at(v, kp);
      if (const ParamSpec* e = find_spec(spec.extras, k)) {
        b.extras.set(k, value(v, *e, kp, "'" + slot + "'"));
      } else if (const SlotSpec* c = find_child(spec, k)) {
        b.children.push_back(block(v, *c, slot + "." + k, kp));
      } else if (const ParamSpec* p = find_spec(b.factory->params, k)) {
        b.params.set(k, value(v, *p, kp, "plugin '" + b.plugin + "'"));
      } else {
        fail(loc_, key_node, kp,
             "unknown key '" + k + "' in '" + slot + "' (plugin '" + b.plugin + "')" +
                 suggestion(k, valid) + "; valid keys: " + join(valid));
      }
    }
    for (const ParamSpec& e : spec.extras)
      if (!given.count(e.name)) b.extras.set(e.name, default_value(e, "slot '" + slot + "'"));
    for (const ParamSpec& p : b.factory->params)
      if (!given.count(p.name))
        b.params.set(p.name, default_value(p, "plugin '" + b.plugin + "' (" +
                                                  b.factory->library_path + ")"));
    return b;
  }

  // A core section: a mapping whose keys are all declared by the schema (no plugin).
  ConfigBlock section(const YAML::Node& node, const SlotSpec& spec, const std::string& slot,
                      const std::string& path) {
    ConfigBlock b;
    b.key = spec.key;
    b.slot = slot;
    b.params.instance_name = slot;
    b.params.base_dir = base_dir_;
    std::vector<std::string> valid;
    for (const auto& e : spec.extras) valid.push_back(e.name);
    std::set<std::string> given;
    if (node.IsDefined() && !node.IsNull()) {
      if (!node.IsMap()) fail(loc_, node, path, "'" + slot + "' must be a mapping of keys");
      for (const auto& [k, key_node, v] : map_entries(node, path, loc_)) {
        const ParamSpec* e = find_spec(spec.extras, k);
        if (e == nullptr)
          fail(loc_, key_node, child_path(path, k),
               "unknown key '" + k + "' in '" + slot + "'" + suggestion(k, valid) +
                   "; valid keys: " + join(valid));
        b.extras.set(k, value(v, *e, child_path(path, k), "'" + slot + "'"));
        b.where[k] = loc_.at(v, child_path(path, k));
        given.insert(k);
      }
    }
    for (const ParamSpec& e : spec.extras)
      if (!given.count(e.name)) b.extras.set(e.name, default_value(e, "section '" + slot + "'"));
    return b;
  }

 private:
  static const ParamSpec* find_spec(const ParamList& list, const std::string& key) {
    for (const ParamSpec& s : list)
      if (s.name == key) return &s;
    return nullptr;
  }
  static const SlotSpec* find_child(const SlotSpec& spec, const std::string& key) {
    for (const SlotSpec& c : spec.children)
      if (c.key == key) return &c;
    return nullptr;
  }
  ParamValue value(const YAML::Node& v, const ParamSpec& spec, const std::string& path,
                   const std::string& owner) {
    ParamValue out;
    std::string why;
    if (!to_param_value(v, spec, out, why))
      fail(loc_, v, path, "bad value for '" + spec.name + "' of " + owner + ": " + why);
    return out;
  }
  static ParamValue default_value(const ParamSpec& spec, const std::string& owner) {
    ParamValue out;
    std::string why;
    if (!default_param_value(spec, out, why))
      throw ConfigError(owner + " declares an unusable default for '" + spec.name + "': " + why);
    return out;
  }

  const Locator& loc_;
  PluginRegistry& registry_;
  std::string base_dir_;
};

void emit_block(YAML::Emitter& e, const ConfigBlock& b, bool with_paths) {
  e << YAML::BeginMap;
  if (!b.plugin.empty()) e << YAML::Key << "plugin" << YAML::Value << b.plugin;
  if (b.params.instance_name != b.slot)
    e << YAML::Key << "name" << YAML::Value << b.params.instance_name;
  if (!b.library.empty())
    e << YAML::Key << "library" << YAML::Value
      << (with_paths && b.factory ? b.factory->library_path : b.library);
  for (const auto& [k, v] : b.extras.values()) e << YAML::Key << k << YAML::Value << param_value_to_yaml(v);
  for (const auto& [k, v] : b.params.values())
    e << YAML::Key << k << YAML::Value << param_value_to_yaml(v);
  for (const ConfigBlock& c : b.children) {
    e << YAML::Key << c.key << YAML::Value;
    emit_block(e, c, with_paths);
  }
  e << YAML::EndMap;
}

std::string fnv1a_hex(const std::string& text) {
  // The offset basis of the first release (FNV's with a digit dropped): datasets and run
  // directories hold digests made with it, and a resume compares them, so it stays.
  const std::uint64_t h = fnv1a64(text, 1469598103934665603ULL);
  std::ostringstream os;
  os << std::hex;
  os.width(16);
  os.fill('0');
  os << h;
  return os.str();
}

}  // namespace

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set " + text + ": expected KEY=VALUE, e.g. --set modes.0.weight=2");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

const ConfigBlock* ConfigBlock::child(const std::string& key) const {
  for (const ConfigBlock& c : children)
    if (c.key == key) return &c;
  return nullptr;
}

namespace {

// A core section from the table its owner declares (core/common/option_table.h): filled with its
// defaults when the file leaves it out.
template <class Options>
SlotSpec section_of(const OptionTable<Options>& table, bool list = false) {
  SlotSpec s{table.section(), "", list, table.doc(), table.params(), {}};
  s.default_present = !list;
  return s;
}

}  // namespace

// The sections of schema version 1. A core section's keys are declared by the part of the core that
// reads it, beside its struct (episode/episode_options.h, mpc/mpc_options.h, rl/rl_env_options.h,
// scene/scene_sampler.h, scene/appearance.h, scene/world_config.h, training/ablation_options.h);
// a plugin slot's keys by its plugin.
void check_slots(const std::vector<SlotSpec>& slots) {
  std::map<std::string, const SlotSpec*> seen;
  for (const SlotSpec& s : slots) {
    if (const auto it = seen.find(s.key); it != seen.end())
      throw ConfigError("the config schema declares the section '" + s.key + "' twice: '" + it->second->doc + "' and '" +
                        s.doc + "'");
    seen[s.key] = &s;
    std::set<std::string> keys;
    for (const ParamSpec& p : s.extras)
      if (!keys.insert(p.name).second)
        throw ConfigError("the config schema declares the key '" + s.key + "." + p.name + "' twice");
    check_slots(s.children);
  }
}

const std::vector<SlotSpec>& pipeline_slots() {
  static const std::vector<SlotSpec> slots = [] {
    SlotSpec physics{"physics", "physics", false, physics_table().doc(), physics_table().params(), {}};
    SlotSpec curve{"curve", "reward_curve", false, "reward curve of this mode (default: the curve the mode names)", {}, {}};
    return std::vector<SlotSpec>{
        physics,
        section_of(robot_table()),
        section_of(scene_table()),
        section_of(appearance_table()),
        section_of(camera_table(), true),
        section_of(episode_table()),
        section_of(mpc_table()),
        section_of(rl_env_table()),
        {"renderer", "renderer", false, "the renderer that draws every camera", {}, {}},
        {"grasp", "grasp", false, "the grasp candidate sampler", {}, {}},
        {"planner", "planner", false, "the joint-space motion planner", {}, {}},
        {"modes", "failure_mode", true, "the mix of failure modes to generate",
         {param_double("weight", 1.0, 0.0, {}, "relative share of this mode in the mix")}, {curve}},
        {"scorer", "scorer", false, "the reward model used by eval, mpc and serve", {}, {}},
        {"trainer", "trainer", false, "the reward-model trainer used by train and ablate", {}, {}},
        section_of(ablate_table()),
    };
  }();
  static const bool checked = (check_slots(slots), true);
  (void)checked;
  return slots;
}

WorldConfig PipelineConfig::world() const {
  WorldConfig w;
  w.source = source();
  w.base_dir = base_dir();
  w.robot = require("robot").extras;
  w.scene = require("scene").extras;
  for (const char* section : {"robot", "scene"})
    for (const auto& [key, where] : require(section).where) w.where[std::string(section) + "." + key] = where;
  if (const ConfigBlock* appearance = slot("appearance")) w.appearance = appearance->extras;
  for (const ConfigBlock& c : slot_list("cameras")) w.cameras.push_back({c.slot, c.extras});
  if (const ConfigBlock* physics = slot("physics")) w.physics = physics->extras;
  return w;
}

PipelineConfig PipelineConfig::load(const std::string& path,
                                    const std::vector<Override>& overrides,
                                    PluginRegistry& registry) {
  std::ifstream in(path);
  if (!in) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw ConfigError(path + ": config file does not exist");
    throw ConfigError(path + ": config file cannot be read");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  std::error_code ec;
  std::string base = fs::absolute(path, ec).parent_path().string();
  return parse(ss.str(), path, base, overrides, registry);
}

PipelineConfig PipelineConfig::parse(const std::string& text, const std::string& name,
                                     const std::string& base_dir,
                                     const std::vector<Override>& overrides,
                                     PluginRegistry& registry) {
  Locator loc(name, overrides);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(yaml_syntax_error(name, text, e));
  }
  if (root.IsDefined() && !root.IsNull() && !root.IsMap())
    fail(loc, root, "", "the config must be a mapping of sections (schema_version, physics, ...)");
  for (const Override& o : overrides) apply_override(root, o);
  if (!root.IsDefined() || root.IsNull() || root.size() == 0)
    throw ConfigError(name + ": the config is empty; it needs at least 'schema_version: " +
                      std::to_string(kSchemaVersion) + "'");

  PipelineConfig cfg;
  cfg.source_ = name;
  cfg.base_dir_ = base_dir;
  Checker checker(loc, registry, base_dir);

  std::vector<std::string> valid{"schema_version"};
  for (const SlotSpec& s : pipeline_slots()) valid.push_back(s.key);

  const auto entries = map_entries(root, "", loc);
  bool have_version = false;
  for (const auto& [key, key_node, node] : entries) {
    if (key == "schema_version") {
      have_version = true;
      if (!node.IsScalar() || node.Scalar() != std::to_string(kSchemaVersion))
        fail(loc, node, key,
             "unsupported schema_version '" + (node.IsScalar() ? node.Scalar() : "?") +
                 "'; this version of DenseReward reads schema_version " +
                 std::to_string(kSchemaVersion));
      continue;
    }
    const SlotSpec* spec = nullptr;
    for (const SlotSpec& s : pipeline_slots())
      if (s.key == key) spec = &s;
    if (spec == nullptr)
      fail(loc, key_node, key,
           "unknown section '" + key + "'" + suggestion(key, valid) + "; valid sections: " +
               join(valid));
    if (spec->list) {
      if (!node.IsSequence())
        fail(loc, node, key, "'" + key + "' must be a list of { plugin: NAME, ... } entries");
      if (node.size() == 0) fail(loc, node, key, "'" + key + "' is an empty list");
      std::vector<ConfigBlock> blocks;
      for (size_t i = 0; i < node.size(); ++i)
        blocks.push_back(checker.block(node[i], *spec, key + "[" + std::to_string(i) + "]",
                                       key + "." + std::to_string(i)));
      if (key == "modes") check_mode_labels(blocks, node, loc, registry);
      cfg.lists_[key] = std::move(blocks);
    } else {
      cfg.slots_[key] = checker.block(node, *spec, key, key);
    }
  }
  if (!have_version)
    throw ConfigError(name + ": missing 'schema_version: " + std::to_string(kSchemaVersion) +
                      "' at the top of the config");
  for (const SlotSpec& s : pipeline_slots())
    if (s.default_present && !s.list && !cfg.slots_.count(s.key))
      cfg.slots_[s.key] = checker.block(YAML::Node(), s, s.key, s.key);
  for (const SlotSpec& s : pipeline_slots())
    if (cfg.slots_.count(s.key) || cfg.lists_.count(s.key)) cfg.order_.push_back(s.key);
  return cfg;
}

ConfigBlock PipelineConfig::block(const std::string& key, const std::vector<Override>& overrides,
                                  const std::string& name, const std::string& base_dir, PluginRegistry& registry) {
  const SlotSpec* spec = nullptr;
  for (const SlotSpec& s : pipeline_slots())
    if (s.key == key && !s.list) spec = &s;
  if (spec == nullptr) throw ConfigError(name + ": '" + key + "' is not a single block of the config");
  Locator loc(name, overrides);
  YAML::Node root(YAML::NodeType::Map);
  for (const Override& o : overrides) apply_override(root, o);
  Checker checker(loc, registry, base_dir);
  return checker.block(root[key], *spec, key, key);
}

const ConfigBlock* PipelineConfig::slot(const std::string& key) const {
  auto it = slots_.find(key);
  return it == slots_.end() ? nullptr : &it->second;
}

const std::vector<ConfigBlock>& PipelineConfig::slot_list(const std::string& key) const {
  static const std::vector<ConfigBlock> empty;
  auto it = lists_.find(key);
  return it == lists_.end() ? empty : it->second;
}

const ConfigBlock& PipelineConfig::require(const std::string& key) const {
  if (const ConfigBlock* b = slot(key)) return *b;
  for (const SlotSpec& s : pipeline_slots())
    if (s.key == key)
      throw ConfigError(source_ + ": this command needs a '" + key + "' section (" + s.doc +
                        "), e.g. '" + key + ": { plugin: NAME }'");
  throw ConfigError(source_ + ": this command needs a '" + key + "' section");
}

std::vector<const ConfigBlock*> PipelineConfig::plugin_blocks() const {
  std::vector<const ConfigBlock*> out;
  std::function<void(const ConfigBlock&)> add = [&](const ConfigBlock& b) {
    if (b.factory != nullptr) out.push_back(&b);
    for (const ConfigBlock& c : b.children) add(c);
  };
  for (const std::string& key : order_) {
    if (const ConfigBlock* b = slot(key)) add(*b);
    for (const ConfigBlock& b : slot_list(key)) add(b);
  }
  return out;
}

namespace {
std::string emit_config(const std::vector<std::string>& order,
                        const std::function<const ConfigBlock*(const std::string&)>& slot,
                        const std::function<const std::vector<ConfigBlock>&(const std::string&)>& list,
                        bool with_paths) {
  YAML::Emitter e;
  e << YAML::BeginMap << YAML::Key << "schema_version" << YAML::Value << kSchemaVersion;
  for (const std::string& key : order) {
    e << YAML::Key << key << YAML::Value;
    if (const ConfigBlock* b = slot(key)) {
      emit_block(e, *b, with_paths);
    } else {
      e << YAML::BeginSeq;
      for (const ConfigBlock& b : list(key)) emit_block(e, b, with_paths);
      e << YAML::EndSeq;
    }
  }
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}
}  // namespace

std::string PipelineConfig::effective_yaml() const {
  return emit_config(order_, [this](const std::string& k) { return slot(k); },
                     [this](const std::string& k) -> const std::vector<ConfigBlock>& {
                       return slot_list(k);
                     },
                     true);
}

std::string PipelineConfig::digest() const {
  // Library paths are left out: the same config gives the same digest on every machine.
  return fnv1a_hex(emit_config(order_, [this](const std::string& k) { return slot(k); },
                               [this](const std::string& k) -> const std::vector<ConfigBlock>& {
                                 return slot_list(k);
                               },
                               false));
}

}  // namespace densereward
