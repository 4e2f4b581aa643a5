// A bounding-box test in front of MuJoCo's narrow phase, for pairs of boxes, cylinders and
// ellipsoids.
//
// MuJoCo 2.2 sends a geom pair to the narrow phase when their bounding spheres are within the
// margin. A box's sphere is as large as its diagonal: the table's reaches 0.8 m and the floor's
// 8.5 m, so every robot geom is tested against both at every step, the cylinders by libccd's
// MPR. Those tests were 44 per step on the MPC scene and found contact in one. Two oriented
// boxes that enclose the geoms and are separated by more than the margin prove the geoms cannot
// touch, and the narrow phase returns no contact for such pairs, so answering "no contact"
// without calling it changes nothing: the simulation is bit for bit the same, about 12% faster
// per step on that scene. MuJoCo exposes its collision table (mjCOLLISIONFUNC) for replacing
// pair functions; this wraps the entries of those pairs and calls the original ones.
#pragma once

#include <mujoco/mujoco.h>

namespace densereward::mujoco_prefilter {

// Whether the oriented boxes enclosing geoms g1 and g2 (their current poses in `d`), grown by
// `margin`, are separated (15-axis separating-axis test). False for geom types without a tight
// enclosing box (planes, height fields, meshes): those are never skipped.
bool separated(const mjModel* m, const mjData* d, int g1, int g2, mjtNum margin);

// Wraps the collision-table entries of box, cylinder and ellipsoid pairs (with each other and with
// spheres and capsules) once per process; later calls do nothing.
void install();

// The pair function install() replaced for (type1, type2), or the current one when not wrapped.
mjfCollision original(int type1, int type2);

}  // namespace densereward::mujoco_prefilter
