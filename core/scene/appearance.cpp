#include "core/scene/appearance.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/common/errors.h"
#include "core/common/json.h"
#include "core/common/seed_hash.h"
#include "core/scene/scene_sampler.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

const char* const kProcedural[] = {"checker", "gradient", "noise"};
bool procedural(const std::string& name) {
  return std::find(std::begin(kProcedural), std::end(kProcedural), name) != std::end(kProcedural);
}

// The key light of every scene: where the one light of a plain scene sits.
const Vec3 kKeyPosition(0.6, -0.4, 1.6);
const Vec3 kKeyDirection(-0.1, 0.2, -1.0);

Json rgb_json(const Eigen::Vector3f& c) { return Json::array({c.x(), c.y(), c.z()}); }
Json vec_json(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double uniform(double a, double b) { return a == b ? a : std::uniform_real_distribution<double>(a, b)(rng_); }
  double uniform(const Eigen::Vector2d& r) { return uniform(r.x(), r.y()); }
  bool chance(double p) { return p > 0 && uniform(0.0, 1.0) < p; }
  size_t pick(size_t n) { return std::uniform_int_distribution<size_t>(0, n - 1)(rng_); }
  Eigen::Vector3f colour(float lo, float hi) {
    return {static_cast<float>(uniform(lo, hi)), static_cast<float>(uniform(lo, hi)), static_cast<float>(uniform(lo, hi))};
  }
  Vec3 offset(double j) { return j > 0 ? Vec3(uniform(-j, j), uniform(-j, j), uniform(-j, j)) : Vec3::Zero(); }

 private:
  std::mt19937_64 rng_;
};

// A texture of `name` with its colours (procedural) and repeat drawn.
Texture draw_texture(const std::string& name, const TextureSet& set, const Eigen::Vector2d& repeat, Draw& d) {
  Texture t;
  t.name = name;
  t.repeat = static_cast<float>(d.uniform(repeat));
  if (name == "checker") {
    t.kind = Texture::Kind::kChecker;
    t.rgb1 = d.colour(0.45f, 1.0f);
    t.rgb2 = d.colour(0.0f, 0.55f);
  } else if (name == "gradient") {
    t.kind = Texture::Kind::kGradient;
    t.rgb1 = d.colour(0.3f, 1.0f);
    t.rgb2 = d.colour(0.0f, 0.7f);
  } else if (name == "noise") {
    t.kind = Texture::Kind::kNoise;
    t.rgb1 = d.colour(0.2f, 0.9f);
    t.rgb2 = d.colour(0.0f, 1.0f);
    t.noise = static_cast<float>(d.uniform(0.05, 0.4));
  } else {
    t.kind = Texture::Kind::kImage;
    t.image = set.image(name);
  }
  return t;
}

}  // namespace

const OptionTable<AppearanceOptions>& appearance_table() {
  using O = AppearanceOptions;
  static const OptionTable<O> table =
      OptionTable<O>("appearance",
                     "what the cameras see, drawn per episode: textures, materials, lights, camera jitter (all off by default)")
          .texts("table_textures", &O::table_textures,
                 "textures drawn for the table: checker, gradient, noise or image files (relative to this config)")
          .texts("floor_textures", &O::floor_textures, "textures drawn for the floor")
          .texts("object_textures", &O::object_textures, "textures drawn for objects and containers")
          .number("object_texture_share", &O::object_texture_share, 0.0, 1.0,
                  "share of objects and containers that get one of object_textures")
          .vector("table_texture_repeat", &O::table_texture_repeat, 0.01, 1000.0,
                  "[min, max] texture tiles per metre on the table and floor", true)
          .vector("object_texture_repeat", &O::object_texture_repeat, 0.01, 1000.0,
                  "[min, max] texture tiles per metre on objects", true)
          .numbers("object_rgba", &O::object_rgba, 0.0, 1.0,
                   "the target object's colour [r, g, b, a] instead of its library colour (before color_jitter); "
                   "[]: the library's")
          .number("color_jitter", &O::color_jitter, 0.0, 1.0, "+- on every RGB channel of the scene's bodies")
          .number("robot_color_jitter", &O::robot_color_jitter, 0.0, 1.0, "+- on the robot's RGB (one offset per episode)")
          .vector("specular", &O::specular, 0.0, 1.0, "[min, max] specular of the scene's materials", true)
          .vector("shininess", &O::shininess, 0.0, 1.0, "[min, max] shininess of the scene's materials", true)
          .vector("reflectance", &O::reflectance, 0.0, 1.0,
                  "[min, max] reflectance of the table (drawn when the renderer's reflections are on)", true)
          .vector("lights", &O::lights, 1.0, 8.0, "[min, max] number of lights", true)
          .vector("light_intensity", &O::light_intensity, 0.0, 2.0, "[min, max] diffuse level of each light", true)
          .number("light_color_jitter", &O::light_color_jitter, 0.0, 1.0, "+- on each light's RGB")
          .number("light_position_jitter", &O::light_position_jitter, 0.0, 2.0, "+- metres per axis on the key light")
          .number("directional_share", &O::directional_share, 0.0, 1.0, "share of lights that are suns (direction only)")
          .number("shadow_share", &O::shadow_share, 0.0, 1.0, "share of lights that cast shadows")
          .number("camera_position_jitter", &O::camera_position_jitter, 0.0, 1.0,
                  "+- metres per axis on each world camera's position")
          .number("camera_target_jitter", &O::camera_target_jitter, 0.0, 1.0,
                  "+- metres per axis on the point each world camera looks at")
          .number("camera_fovy_jitter", &O::camera_fovy_jitter, 0.0, 40.0, "+- degrees on each world camera's field of view")
          .number("view_margin", &O::view_margin, 0.0, 0.45,
                  "the object's centre must lie this share of the image inside every world camera, or the episode "
                  "is rejected (object out of view)")
          .check([](const O& o) {
            if (!o.object_rgba.empty() && o.object_rgba.size() != 4)
              throw ConfigError("appearance.object_rgba: a colour is 4 numbers [r, g, b, a] (or [] for the library's), got " +
                                std::to_string(o.object_rgba.size()));
            if (o.lights.x() != std::floor(o.lights.x()) || o.lights.y() != std::floor(o.lights.y()))
              throw ConfigError("appearance.lights: the number of lights is a whole number, got [" +
                                std::to_string(o.lights.x()) + ", " + std::to_string(o.lights.y()) + "]");
          });
  return table;
}

ParamList appearance_params() { return appearance_table().params(); }
AppearanceOptions appearance_options(const Params& section) { return appearance_table().read(section); }

TextureSet::TextureSet(const AppearanceOptions& o, const std::string& base_dir) {
  for (const auto& [key, names] : {std::pair<const char*, const std::vector<std::string>*>{"table_textures", &o.table_textures},
                                   {"floor_textures", &o.floor_textures},
                                   {"object_textures", &o.object_textures}})
    for (const std::string& name : *names) {
      if (procedural(name) || images_.count(name)) continue;
      const fs::path path = fs::path(name).is_absolute() || base_dir.empty() ? fs::path(name) : fs::path(base_dir) / name;
      std::error_code ec;
      if (!fs::is_regular_file(path, ec))
        throw ConfigError(std::string("appearance.") + key + ": texture '" + name + "' is neither checker, gradient, noise " +
                          "nor an image file (looked for " + path.lexically_normal().string() + ")");
      const cv::Mat bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
      if (bgr.empty())
        throw ConfigError(std::string("appearance.") + key + ": cannot decode the image '" + path.lexically_normal().string() +
                          "' (PNG, JPEG, BMP, TIFF or WebP)");
      if (bgr.cols > 4096 || bgr.rows > 4096)
        throw ConfigError(std::string("appearance.") + key + ": the image '" + path.lexically_normal().string() + "' is " +
                          std::to_string(bgr.cols) + " x " + std::to_string(bgr.rows) + " px; textures are at most 4096 px a side");
      cv::Mat rgb;
      cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
      auto image = std::make_shared<Image>();
      image->width = rgb.cols;
      image->height = rgb.rows;
      image->channels = 3;
      image->pixels.assign(rgb.data, rgb.data + rgb.total() * 3);
      images_[name] = std::move(image);
    }
}

std::shared_ptr<const Image> TextureSet::image(const std::string& name) const {
  auto it = images_.find(name);
  return it == images_.end() ? nullptr : it->second;
}

void apply_appearance(const AppearanceOptions& o, const TextureSet& textures, const std::vector<CameraSpec>& cameras,
                      std::uint64_t seed, SceneInstance& scene) {
  // One stream of its own, so that turning appearance on changes no placement, grasp or plan.
  Draw d(splitmix64(seed ^ fnv1a64("appearance")));
  Json bodies = Json::array();
  for (BodySpec& b : scene.bodies) {
    const bool surface = b.role == BodySpec::Role::kTable || b.name == "floor";
    const auto& names = b.role == BodySpec::Role::kTable ? o.table_textures
                        : b.name == "floor"               ? o.floor_textures
                                                          : o.object_textures;
    Material m;
    m.specular = static_cast<float>(d.uniform(o.specular));
    m.shininess = static_cast<float>(d.uniform(o.shininess));
    if (b.role == BodySpec::Role::kTable) m.reflectance = static_cast<float>(d.uniform(o.reflectance));
    if (!names.empty() && (surface || d.chance(o.object_texture_share)))
      m.texture = draw_texture(names[d.pick(names.size())], textures,
                               surface ? o.table_texture_repeat : o.object_texture_repeat, d);
    Eigen::Vector3f jitter = Eigen::Vector3f::Zero();
    if (o.color_jitter > 0) jitter = d.colour(static_cast<float>(-o.color_jitter), static_cast<float>(o.color_jitter));
    for (Geometry& g : b.visuals.empty() ? b.geoms : b.visuals) {
      if (b.role == BodySpec::Role::kObject && o.object_rgba.size() == 4)
        for (int k = 0; k < 4; ++k) g.rgba[k] = static_cast<float>(o.object_rgba[static_cast<size_t>(k)]);
      // A textured surface shows its texture's own colours (the geom's colour multiplies them).
      if (m.texture.kind != Texture::Kind::kNone) g.rgba.head<3>().setConstant(1.0f);
      for (int k = 0; k < 3; ++k) g.rgba[k] = std::clamp(g.rgba[k] + jitter[k], 0.0f, 1.0f);
      g.material = m;
    }
    const Geometry& first = (b.visuals.empty() ? b.geoms : b.visuals).front();
    Json entry{{"body", b.name},
               {"rgba", Json::array({first.rgba[0], first.rgba[1], first.rgba[2], first.rgba[3]})},
               {"specular", m.specular},
               {"shininess", m.shininess},
               {"reflectance", m.reflectance}};
    if (m.texture.kind != Texture::Kind::kNone) {
      Json t{{"name", m.texture.name}, {"repeat", m.texture.repeat}};
      if (m.texture.kind != Texture::Kind::kImage) {
        t["rgb1"] = rgb_json(m.texture.rgb1);
        t["rgb2"] = rgb_json(m.texture.rgb2);
      }
      if (m.texture.kind == Texture::Kind::kNoise) t["noise"] = m.texture.noise;
      entry["texture"] = t;
    }
    bodies.push_back(entry);
  }
  scene.robot_rgb_offset.setZero();
  if (o.robot_color_jitter > 0)
    scene.robot_rgb_offset = d.colour(static_cast<float>(-o.robot_color_jitter), static_cast<float>(o.robot_color_jitter));

  scene.lights.clear();
  const int n_lights = static_cast<int>(std::lround(d.uniform(o.lights.x(), o.lights.y() + 1 - 1e-9) - 0.5));
  Json lights = Json::array();
  Vec3 table_centre(0.45, 0.0, 0.0);  // the fill lights aim at the middle of the table top
  for (const BodySpec& b : scene.bodies)
    if (b.role == BodySpec::Role::kTable) table_centre = Vec3(b.pose.translation().x(), b.pose.translation().y(), scene.table_height);
  for (int i = 0; i < std::max(1, n_lights); ++i) {
    LightSpec l;
    if (i == 0) {
      l.position = kKeyPosition + d.offset(o.light_position_jitter);
      l.direction = kKeyDirection;
    } else {  // a fill light somewhere above the table, aimed at its middle
      const double a = d.uniform(-M_PI, M_PI), r = d.uniform(0.6, 1.4);
      l.position = table_centre + Vec3(r * std::cos(a), r * std::sin(a), d.uniform(0.8, 2.0));
      l.direction = (table_centre - l.position).normalized();
    }
    const float level = static_cast<float>(d.uniform(o.light_intensity));
    l.diffuse.setConstant(level);
    if (o.light_color_jitter > 0)
      for (int k = 0; k < 3; ++k)
        l.diffuse[k] = std::clamp(level + static_cast<float>(d.uniform(-o.light_color_jitter, o.light_color_jitter)), 0.0f, 2.0f);
    l.directional = d.chance(o.directional_share);
    l.cast_shadow = d.chance(o.shadow_share);
    scene.lights.push_back(l);
    lights.push_back(Json{{"position", vec_json(l.position)},
                          {"direction", vec_json(l.direction.normalized())},
                          {"diffuse", rgb_json(l.diffuse)},
                          {"directional", l.directional},
                          {"cast_shadow", l.cast_shadow}});
  }

  scene.cameras = cameras;
  Json cams = Json::array();
  for (CameraSpec& c : scene.cameras) {
    if (c.mount == "world") {
      c.position += d.offset(o.camera_position_jitter);
      c.target += d.offset(o.camera_target_jitter);
      if (o.camera_fovy_jitter > 0)
        c.fovy_deg = std::clamp(c.fovy_deg + d.uniform(-o.camera_fovy_jitter, o.camera_fovy_jitter), 5.0, 150.0);
    }
    cams.push_back(Json{{"name", c.name},
                        {"mount", c.mount},
                        {"position", vec_json(c.position)},
                        {"target", vec_json(c.target)},
                        {"up", vec_json(c.up)},
                        {"fovy_deg", c.fovy_deg},
                        {"width", c.width},
                        {"height", c.height}});
  }
  scene.view_margin = o.view_margin;
  scene.appearance = json_text(Json{{"bodies", bodies},
                                    {"robot_rgb_offset", rgb_json(scene.robot_rgb_offset)},
                                    {"lights", lights},
                                    {"cameras", cams}});
}

CameraSpec as_drawn(CameraSpec camera, const std::string& source, const SceneInstance& scene) {
  for (const CameraSpec& c : scene.cameras)
    if (c.name == source) {
      camera.mount = c.mount;
      camera.position = c.position;
      camera.target = c.target;
      camera.up = c.up;
      camera.fovy_deg = c.fovy_deg;
    }
  return camera;
}

}  // namespace densereward
