// antipodal: classical parallel-jaw grasp sampling on a fused point cloud.
//
// 1. Every view's masked depth pixels are back-projected to the world; normals come from the depth
//    image's neighbours and are turned toward the camera. Views are fused on a voxel grid.
// 2. Seeded samples: a surface point p1 with outward normal n1 gives a closing direction d = -n1;
//    the farthest cloud point p2 near the line p1 + t d (t < the gripper's opening) whose normal
//    lies within the friction cone of d closes the pair.
// 3. The approach axis is the most downward direction perpendicular to d; the pair is rejected
//    when a finger pad or the palm would overlap the cloud or the table.
// 4. Candidates are scored (antipodality, approach from above, centring), near-duplicates
//    removed, and the best `max_candidates` returned; with none, "no grasp: " and how many
//    samples failed each condition.
// Written by hand: no Debian package samples antipodal grasps (GPD and GraspNet are not packaged).
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <tuple>

#include "densereward/grasp_sampler.h"
#include "densereward/number_text.h"
#include "densereward/plugin.h"

namespace {

using namespace densereward;

struct Point {
  Vec3 p;
  Vec3 n;  // outward unit normal
};

class AntipodalSampler final : public GraspSampler {
 public:
  using Interface = GraspSampler;
  static constexpr const char* kName = "antipodal";
  static constexpr const char* kDoc = "antipodal parallel-jaw grasps on the fused RGB-D point cloud";
  static ParamList declare_params() {
    return {param_int("max_candidates", 50, 1, 1000, "most candidates returned"),
            param_int("samples", 1500, 10, 100000, "surface points tried"),
            param_double("voxel", 0.003, 0.0005, 0.05, "fusion grid size (m)"),
            param_double("friction_angle_deg", 20.0, 1.0, 60.0, "half-angle of the antipodal cone (deg)"),
            param_double("line_radius", 0.004, 0.0005, 0.05, "distance from the closing line that counts as on it (m)"),
            param_double("finger_clearance", 0.01, 0.0, 0.05, "opening beyond the object's width (m)"),
            param_double("table_clearance", 0.004, 0.0, 0.05, "gap kept between fingertips and the table (m)"),
            param_double("min_verticality", 0.5, -1.0, 1.0,
                         "smallest cosine between the approach axis and straight down")};
  }
  explicit AntipodalSampler(const Params& p)
      : max_candidates_(static_cast<int>(p.get_int("max_candidates"))),
        samples_(static_cast<int>(p.get_int("samples"))), voxel_(p.get_double("voxel")),
        cos_friction_(std::cos(p.get_double("friction_angle_deg") * M_PI / 180.0)),
        line_radius_(p.get_double("line_radius")), clearance_(p.get_double("finger_clearance")),
        table_clearance_(p.get_double("table_clearance")), min_vertical_(p.get_double("min_verticality")) {}

  Result<std::vector<GraspCandidate>> sample(const GraspRequest& r) override {
    if (r.views.empty()) return Status::error("antipodal: no views given");
    const std::vector<Point> cloud = fuse(r);
    std::vector<GraspCandidate> out;
    if (cloud.size() < 10)
      return Status::error(std::string(kNoGrasp) + "the cameras saw " + std::to_string(cloud.size()) +
                           " surface points of the object (at least 10 are needed)");
    Vec3 centroid = Vec3::Zero();
    for (const Point& q : cloud) centroid += q.p;
    centroid /= static_cast<double>(cloud.size());

    std::mt19937_64 rng(r.seed);
    std::uniform_int_distribution<size_t> pick(0, cloud.size() - 1);
    const double max_width = r.gripper.max_opening - clearance_;
    std::vector<GraspCandidate> found;
    int no_pair = 0, steep = 0, colliding = 0;  // why sampled points gave no candidate
    for (int s = 0; s < samples_; ++s) {
      const Point& a = cloud[pick(rng)];
      const Vec3 d = -a.n;  // closing direction from the first finger
      // The farthest point near the line whose normal opposes the first one.
      const Point* b = nullptr;
      double best_t = 0;
      for (const Point& q : cloud) {
        const Vec3 v = q.p - a.p;
        const double t = v.dot(d);
        if (t <= 0.005 || t > max_width) continue;
        if ((v - t * d).norm() > line_radius_) continue;
        if (q.n.dot(d) < cos_friction_) continue;
        if (t > best_t) {
          best_t = t;
          b = &q;
        }
      }
      if (b == nullptr) {
        ++no_pair;
        continue;
      }
      Vec3 y = (b->p - a.p).normalized();
      // Approach: the most downward direction perpendicular to the closing axis.
      Vec3 z = Vec3(0, 0, -1) - Vec3(0, 0, -1).dot(y) * y;
      if (z.norm() < 1e-3) {  // closing axis vertical: cannot come from above
        ++steep;
        continue;
      }
      z.normalize();
      const double vertical = -z.z();
      if (vertical < min_vertical_) {
        ++steep;
        continue;
      }
      const Vec3 x = y.cross(z);
      Vec3 centre = 0.5 * (a.p + b->p);
      const double width = best_t + clearance_;
      // Keep the fingertips above the table.
      const double tip = 0.5 * r.gripper.finger_width * std::abs(x.z()) + 0.01 * vertical;
      const double lowest = r.table_height + table_clearance_ + tip;
      if (centre.z() < lowest) centre.z() = lowest;
      Pose pose = Pose::Identity();
      pose.linear().col(0) = x;
      pose.linear().col(1) = y;
      pose.linear().col(2) = z;
      pose.translation() = centre;
      if (collides(cloud, pose, width, r.gripper)) {
        ++colliding;
        continue;
      }
      GraspCandidate g;
      g.pose = pose;
      g.width = std::min(width, r.gripper.max_opening);
      const double antipodal = std::min(-a.n.dot(y), b->n.dot(y));
      const double centring = (centre - centroid).head<2>().norm();
      g.score = antipodal + 0.5 * vertical - 5.0 * centring;
      found.push_back(g);
    }
    if (found.empty()) {
      // The object offers no antipodal pair: say which condition every sample failed.
      const auto degrees = [](double cosine) { return number_text(std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / M_PI, 3); };
      return Status::error(std::string(kNoGrasp) + "of " + std::to_string(samples_) + " sampled surface points, " +
                           std::to_string(no_pair) + " had no point opposite within the " + number_text(max_width, 3) +
                           " m opening and the " + degrees(cos_friction_) +
                           " degree friction cone (slanted or curved sides, or the object wider than the gripper), " +
                           std::to_string(steep) + " would close along a too steep axis (approach more than " +
                           degrees(min_vertical_) + " degrees from straight down), " + std::to_string(colliding) +
                           " would put a finger into the object or the table");
    }
    std::sort(found.begin(), found.end(), [](const GraspCandidate& l, const GraspCandidate& r2) {
      return l.score > r2.score;
    });
    // Non-maximum suppression: drop near-duplicates of better candidates.
    for (const GraspCandidate& g : found) {
      bool duplicate = false;
      for (const GraspCandidate& k : out) {
        const double dp = (g.pose.translation() - k.pose.translation()).norm();
        const double dy = std::abs(g.pose.linear().col(1).dot(k.pose.linear().col(1)));
        if (dp < 0.008 && dy > std::cos(15.0 * M_PI / 180.0)) duplicate = true;
      }
      if (!duplicate) out.push_back(g);
      if (static_cast<int>(out.size()) >= max_candidates_) break;
    }
    return out;
  }

 private:
  std::vector<Point> fuse(const GraspRequest& r) const {
    std::map<std::tuple<long, long, long>, std::pair<Point, int>> grid;
    for (const RgbdView& v : r.views) {
      if (v.depth == nullptr) continue;
      const int w = v.intrinsics.width, h = v.intrinsics.height;
      auto at = [&](int u, int vv) -> Vec3 {
        const double z = v.depth[static_cast<size_t>(vv) * w + u];
        return Vec3((u - v.intrinsics.cx) / v.intrinsics.fx * z, (vv - v.intrinsics.cy) / v.intrinsics.fy * z, z);
      };
      auto on_target = [&](int u, int vv) {
        const size_t i = static_cast<size_t>(vv) * w + u;
        return v.depth[i] > 0 && (v.target_mask == nullptr || v.target_mask[i] != 0);
      };
      for (int vv = 1; vv + 1 < h; ++vv)
        for (int u = 1; u + 1 < w; ++u) {
          if (!on_target(u, vv) || !on_target(u + 1, vv) || !on_target(u - 1, vv) || !on_target(u, vv + 1) ||
              !on_target(u, vv - 1))
            continue;
          const Vec3 c = at(u, vv);
          const Vec3 du = at(u + 1, vv) - at(u - 1, vv);
          const Vec3 dv = at(u, vv + 1) - at(u, vv - 1);
          Vec3 n = du.cross(dv);
          if (n.norm() < 1e-12) continue;
          n.normalize();
          if (n.dot(c) > 0) n = -n;  // toward the camera: outward on the seen surface
          // Surfaces seen at grazing angles give poor points and normals.
          if (-n.dot(c.normalized()) < 0.2) continue;
          Point p{v.camera_pose * c, v.camera_pose.linear() * n};
          const auto key = std::make_tuple(static_cast<long>(std::floor(p.p.x() / voxel_)),
                                           static_cast<long>(std::floor(p.p.y() / voxel_)),
                                           static_cast<long>(std::floor(p.p.z() / voxel_)));
          auto& cell = grid[key];
          cell.first.p += p.p;
          cell.first.n += p.n;
          cell.second += 1;
        }
    }
    std::vector<Point> out;
    out.reserve(grid.size());
    for (auto& [key, cell] : grid) {
      Point p{cell.first.p / cell.second, cell.first.n};
      if (p.n.norm() < 1e-9) continue;
      p.n.normalize();
      out.push_back(p);
    }
    return out;
  }

  // A pad of each finger (beyond the contact, along the closing axis) and the palm must not
  // contain cloud points.
  static bool collides(const std::vector<Point>& cloud, const Pose& grasp, double width,
                       const GripperGeometry& g) {
    const Pose inv = grasp.inverse();
    const double pad = 0.012;
    for (const Point& q : cloud) {
      const Vec3 l = inv * q.p;
      const bool in_x = std::abs(l.x()) < g.finger_width / 2;
      const bool in_depth = l.z() > -g.finger_depth && l.z() < 0.01;  // pads end just past the TCP
      const bool beyond_fingers = std::abs(l.y()) > width / 2 && std::abs(l.y()) < width / 2 + pad;
      if (in_x && in_depth && beyond_fingers) return true;
      // The palm sits finger_depth behind the fingertips.
      if (l.z() < -g.finger_depth && l.z() > -g.finger_depth - 0.06 && std::abs(l.y()) < 0.1 &&
          std::abs(l.x()) < 0.03)
        return true;
    }
    return false;
  }

  int max_candidates_, samples_;
  double voxel_, cos_friction_, line_radius_, clearance_, table_clearance_, min_vertical_;
};

}  // namespace

DENSEREWARD_PLUGIN("antipodal", "0.1.0", AntipodalSampler)
