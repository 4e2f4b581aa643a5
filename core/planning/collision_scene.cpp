#include "core/planning/collision_scene.h"

#include <fcl/fcl.h>

#include <algorithm>

namespace densereward {
namespace {

using Geom = std::shared_ptr<fcl::CollisionGeometryd>;

Geom make_geometry(const Geometry& g, double pad) {
  switch (g.type) {
    case Geometry::Type::kBox:
      return std::make_shared<fcl::Boxd>(g.size.x() + 2 * pad, g.size.y() + 2 * pad, g.size.z() + 2 * pad);
    case Geometry::Type::kSphere: return std::make_shared<fcl::Sphered>(g.size.x() + pad);
    case Geometry::Type::kCylinder: return std::make_shared<fcl::Cylinderd>(g.size.x() + pad, g.size.y() + 2 * pad);
    case Geometry::Type::kCapsule: return std::make_shared<fcl::Capsuled>(g.size.x() + pad, g.size.y());
    case Geometry::Type::kPlane:
      return std::make_shared<fcl::Halfspaced>(Vec3::UnitZ(), pad);
    case Geometry::Type::kMesh: {
      auto m = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      std::vector<Vec3> verts;
      std::vector<fcl::Triangle> tris;
      for (const auto& v : g.mesh->vertices) verts.push_back(v.cast<double>());
      for (const auto& f : g.mesh->faces) tris.emplace_back(f.x(), f.y(), f.z());
      m->beginModel();
      m->addSubModel(verts, tris);
      m->endModel();
      return m;
    }
  }
  return nullptr;
}

}  // namespace

// One collision object and where it hangs. In a named namespace: CollisionScene::Impl holds them,
// and a member of a type with internal linkage breaks the unity build (-Wsubobject-linkage).
namespace collision_scene_detail {
struct Item {
  std::string owner;  // link or body name
  int index = -1;     // link index (robot) or body index (scene)
  Pose origin = Pose::Identity();
  std::unique_ptr<fcl::CollisionObjectd> object;
};
}  // namespace collision_scene_detail
using collision_scene_detail::Item;

namespace {

bool overlap(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
  if (!a.getAABB().overlap(b.getAABB())) return false;
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  fcl::collide(&a, &b, request, result);
  return result.isCollision();
}

std::pair<std::string, std::string> ordered(const std::string& a, const std::string& b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

}  // namespace

struct CollisionScene::Impl {
  std::vector<Item> robot, scene;
  std::vector<Pose> body_poses;
  std::map<std::string, int> body_index;
  std::set<std::pair<std::string, std::string>> disabled;  // never-checked pairs
  std::set<std::string> attached_disabled;  // bodies the attached object touched when attached

  void place_robot(const std::vector<Pose>& links) {
    for (Item& it : robot) {
      it.object->setTransform(links[static_cast<size_t>(it.index)] * it.origin);
      it.object->computeAABB();
    }
  }
  void place_body(int b) {
    for (Item& it : scene)
      if (it.index == b) {
        it.object->setTransform(body_poses[static_cast<size_t>(b)] * it.origin);
        it.object->computeAABB();
      }
  }
};

CollisionScene::CollisionScene(const RobotKinematics& kin, const std::vector<BodySpec>& bodies,
                               double padding)
    : impl_(std::make_unique<Impl>()), kin_(kin) {
  const RobotSpec& spec = kin.spec();
  for (size_t l = 0; l < spec.links.size(); ++l)
    for (const Geometry& g : spec.links[l].collisions) {
      Item it;
      it.owner = spec.links[l].name;
      it.index = static_cast<int>(l);
      it.origin = g.origin;
      it.object = std::make_unique<fcl::CollisionObjectd>(make_geometry(g, 0.0));
      impl_->robot.push_back(std::move(it));
    }
  for (size_t b = 0; b < bodies.size(); ++b) {
    impl_->body_index[bodies[b].name] = static_cast<int>(b);
    impl_->body_poses.push_back(bodies[b].pose);
    for (const Geometry& g : bodies[b].geoms) {
      Item it;
      it.owner = bodies[b].name;
      it.index = static_cast<int>(b);
      it.origin = g.origin;
      it.object = std::make_unique<fcl::CollisionObjectd>(make_geometry(g, padding));
      impl_->scene.push_back(std::move(it));
    }
    impl_->place_body(static_cast<int>(b));
  }
  // Links joined by a joint are neighbours; so are pairs touching at home (open or closed hand).
  for (const JointSpec& j : spec.joints) impl_->disabled.insert(ordered(j.parent, j.child));
  for (double opening : {0.0, kin.max_opening()}) {
    impl_->place_robot(kin.link_poses(spec.home, kin.finger_position(opening)));
    for (size_t a = 0; a < impl_->robot.size(); ++a) {
      for (size_t b = a + 1; b < impl_->robot.size(); ++b)
        if (impl_->robot[a].owner != impl_->robot[b].owner &&
            overlap(*impl_->robot[a].object, *impl_->robot[b].object))
          impl_->disabled.insert(ordered(impl_->robot[a].owner, impl_->robot[b].owner));
      for (const Item& s : impl_->scene)
        if (overlap(*impl_->robot[a].object, *s.object))
          impl_->disabled.insert(ordered(impl_->robot[a].owner, s.owner));
    }
  }
  finger_position_ = kin.finger_position(kin.max_opening());
}

CollisionScene::~CollisionScene() = default;

void CollisionScene::set_body_pose(const std::string& body, const Pose& pose) {
  auto it = impl_->body_index.find(body);
  if (it == impl_->body_index.end()) return;
  impl_->body_poses[static_cast<size_t>(it->second)] = pose;
  impl_->place_body(it->second);
}

void CollisionScene::attach(const std::string& body, const VecX& q) {
  auto it = impl_->body_index.find(body);
  if (it == impl_->body_index.end()) return;
  attached_ = body;
  attached_offset_ = kin_.ee_pose(q).inverse() * impl_->body_poses[static_cast<size_t>(it->second)];
  // What the object touches now (the table it stands on) it may keep touching while carried.
  impl_->attached_disabled.clear();
  for (const Item& c : impl_->scene) {
    if (c.index != it->second) continue;
    for (const Item& other : impl_->scene)
      if (other.index != it->second && overlap(*c.object, *other.object))
        impl_->attached_disabled.insert(other.owner);
  }
}

void CollisionScene::detach() {
  attached_.clear();
  impl_->attached_disabled.clear();
}

std::string CollisionScene::first_collision(const VecX& q) const {
  const std::vector<Pose> links = kin_.link_poses(q, finger_position_);
  impl_->place_robot(links);
  auto skip = [&](const std::string& a, const std::string& b) {
    return impl_->disabled.count(ordered(a, b)) > 0;
  };
  const int attached = attached_.empty() ? -1 : impl_->body_index.at(attached_);
  if (attached >= 0) {
    impl_->body_poses[static_cast<size_t>(attached)] = kin_.ee_pose(q) * attached_offset_;
    impl_->place_body(attached);
  }
  for (const Item& r : impl_->robot) {
    for (const Item& s : impl_->scene) {
      if (s.index == attached || ignored_.count(s.owner) || skip(r.owner, s.owner)) continue;
      if (overlap(*r.object, *s.object)) return r.owner + " / " + s.owner;
    }
  }
  for (size_t a = 0; a < impl_->robot.size(); ++a)
    for (size_t b = a + 1; b < impl_->robot.size(); ++b) {
      const Item &ra = impl_->robot[a], &rb = impl_->robot[b];
      if (ra.owner == rb.owner || skip(ra.owner, rb.owner)) continue;
      if (overlap(*ra.object, *rb.object)) return ra.owner + " / " + rb.owner;
    }
  if (attached >= 0) {
    // The carried object against everything but what it rested on when it was picked up.
    for (const Item& c : impl_->scene) {
      if (c.index != attached) continue;
      for (const Item& s : impl_->scene) {
        if (s.index == attached || ignored_.count(s.owner) || impl_->attached_disabled.count(s.owner))
          continue;
        if (overlap(*c.object, *s.object)) return c.owner + " / " + s.owner;
      }
    }
  }
  return "";
}

bool CollisionScene::is_valid(const VecX& q, bool avoid_collisions) const {
  if (q.size() != kin_.dof()) return false;
  for (int i = 0; i < q.size(); ++i)
    if (q[i] < kin_.lower_limits()[i] || q[i] > kin_.upper_limits()[i]) return false;
  return !avoid_collisions || first_collision(q).empty();
}

Result<VecX> CollisionScene::solve_ik(const Pose& target, const VecX& seed_q) const {
  const auto r = kin_.solve_ik(target, seed_q);
  if (!r.ok) return Status::error(r.reason);
  return r.q;
}

}  // namespace densereward
