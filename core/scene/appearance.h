// Appearance randomisation: what the cameras see of a scene, drawn from the episode's seed and
// applied to the sampled scene before any engine or renderer sees it. Everything drawn lives in
// the WorldSpec and the camera specs, so each physics backend gets the same scene and the shared
// renderer draws the same pixels for the same state on every engine.
//
// The `appearance:` section (every key off by default, so plain scenes render as before):
//   textures on the table, the floor and the objects (procedural `checker`, `gradient`, `noise`,
//   or an image file relative to the config), materials (specular, shininess, reflectance),
//   colour jitter of the scene and of the robot's paint, lights (count, direction, colour,
//   intensity, shadows, suns), and the world cameras' position, target and field of view.
// What was drawn is recorded per episode (AppearanceDraw::record, the HDF5 "appearance"
// attribute); the cameras' intrinsics and extrinsics are stored per episode beside the frames.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/common/option_table.h"
#include "densereward/params.h"
#include "densereward/renderer.h"
#include "densereward/world.h"

namespace densereward {

struct AppearanceOptions {
  // Texture names: "checker", "gradient", "noise" (colours drawn per episode) or an image file
  // (PNG, JPEG, ...) relative to the config file. Empty: untextured.
  std::vector<std::string> table_textures, floor_textures, object_textures;
  double object_texture_share = 0.5;      // share of objects and containers that get a texture
  Eigen::Vector2d table_texture_repeat{2.0, 6.0};     // tiles per metre
  Eigen::Vector2d object_texture_repeat{15.0, 40.0};  // tiles per metre
  // The target object's colour (RGBA, each in [0, 1]) instead of its library colour, before the
  // jitter; empty: the library's. What a test of a colour cue changes (the white cup made red).
  std::vector<double> object_rgba;
  double color_jitter = 0.0;        // +- on every RGB channel of the scene's bodies
  double robot_color_jitter = 0.0;  // +- on the robot's paint (one offset for all its links)
  Eigen::Vector2d specular{0.5, 0.5}, shininess{0.5, 0.5}, reflectance{0.0, 0.0};  // ranges, [0, 1]
  Eigen::Vector2d lights{1, 1};                // how many lights (whole numbers)
  Eigen::Vector2d light_intensity{0.6, 0.6};   // diffuse level of each light
  double light_color_jitter = 0.0;             // +- on each light's RGB
  double light_position_jitter = 0.0;          // +- metres on the key light's position
  double directional_share = 0.0;              // share of lights that are suns
  double shadow_share = 0.0;                   // share of lights that cast shadows
  double camera_position_jitter = 0.0;  // +- metres per axis, cameras mounted on the world
  double camera_target_jitter = 0.0;    // +- metres per axis of the point looked at
  double camera_fovy_jitter = 0.0;      // +- degrees
  double view_margin = 0.05;  // the object must project this share of the image inside every world camera
};

// The section's table: its keys (types, defaults from AppearanceOptions{}, ranges, docs), reader and JSON.
const OptionTable<AppearanceOptions>& appearance_table();
ParamList appearance_params();
// Reads a checked `appearance:` section: ConfigError naming `appearance.KEY` for a range given
// high to low or a light count that is not a whole number.
AppearanceOptions appearance_options(const Params& section);

// The image textures the options name, loaded once: ConfigError naming the key and the file for
// one that is missing or cannot be decoded.
class TextureSet {
 public:
  TextureSet() = default;
  TextureSet(const AppearanceOptions& options, const std::string& base_dir);
  // The image of a texture name; null for the procedural ones.
  [[nodiscard]] std::shared_ptr<const Image> image(const std::string& name) const;

 private:
  std::map<std::string, std::shared_ptr<const Image>> images_;
};

struct SceneInstance;

// Draws the appearance of one episode from `seed` into the scene (its bodies' materials and
// colours, its lights, its cameras) and records what was drawn in scene.appearance.
void apply_appearance(const AppearanceOptions& options, const TextureSet& textures,
                      const std::vector<CameraSpec>& cameras, std::uint64_t seed, SceneInstance& scene);

// `camera` (a config camera, perhaps resized or renamed for a scorer) placed as this episode drew
// the config camera `source`: its mount, pose and field of view from scene.cameras. A scene with
// no camera of that name leaves `camera` as it is.
CameraSpec as_drawn(CameraSpec camera, const std::string& source, const SceneInstance& scene);

}  // namespace densereward
