#include "collision_prefilter.h"

#include <cmath>
#include <mutex>

namespace densereward::mujoco_prefilter {
namespace {

mjfCollision g_original[mjNGEOMTYPES][mjNGEOMTYPES] = {};

// Half extents of the box that encloses geom g in its own frame.
bool half_extents(const mjModel* m, int g, double h[3]) {
  const mjtNum* s = m->geom_size + 3 * g;
  switch (m->geom_type[g]) {
    case mjGEOM_BOX:
    case mjGEOM_ELLIPSOID: h[0] = s[0], h[1] = s[1], h[2] = s[2]; return true;
    case mjGEOM_CYLINDER: h[0] = s[0], h[1] = s[0], h[2] = s[1]; return true;
    case mjGEOM_SPHERE: h[0] = h[1] = h[2] = s[0]; return true;
    case mjGEOM_CAPSULE: h[0] = s[0], h[1] = s[0], h[2] = s[1] + s[0]; return true;
    default: return false;
  }
}

int prefiltered(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2, mjtNum margin) {
  if (separated(m, d, g1, g2, margin)) return 0;
  return g_original[m->geom_type[g1]][m->geom_type[g2]](m, d, con, g1, g2, margin);
}

}  // namespace

bool separated(const mjModel* m, const mjData* d, int g1, int g2, mjtNum margin) {
  double a[3], b[3];
  if (!half_extents(m, g1, a) || !half_extents(m, g2, b)) return false;
  // geom_xmat is row-major: column k is the geom's axis k in the world.
  const mjtNum* A = d->geom_xmat + 9 * g1;
  const mjtNum* B = d->geom_xmat + 9 * g2;
  double t[3], R[3][3], AR[3][3], ta[3];
  for (int i = 0; i < 3; ++i) t[i] = d->geom_xpos[3 * g2 + i] - d->geom_xpos[3 * g1 + i];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      R[i][j] = A[i] * B[j] + A[3 + i] * B[3 + j] + A[6 + i] * B[6 + j];  // axis i of A . axis j of B
      AR[i][j] = std::fabs(R[i][j]) + 1e-9;  // the epsilon keeps near-parallel edge axes conservative
    }
  for (int i = 0; i < 3; ++i) ta[i] = A[i] * t[0] + A[3 + i] * t[1] + A[6 + i] * t[2];
  for (int i = 0; i < 3; ++i)  // A's face axes
    if (std::fabs(ta[i]) > a[i] + b[0] * AR[i][0] + b[1] * AR[i][1] + b[2] * AR[i][2] + margin) return true;
  for (int j = 0; j < 3; ++j) {  // B's face axes
    const double tb = ta[0] * R[0][j] + ta[1] * R[1][j] + ta[2] * R[2][j];
    if (std::fabs(tb) > a[0] * AR[0][j] + a[1] * AR[1][j] + a[2] * AR[2][j] + b[j] + margin) return true;
  }
  for (int i = 0; i < 3; ++i)  // the nine edge-edge axes
    for (int j = 0; j < 3; ++j) {
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = a[i1] * AR[i2][j] + a[i2] * AR[i1][j];
      const double rb = b[j1] * AR[i][j2] + b[j2] * AR[i][j1];
      if (std::fabs(ta[i2] * R[i1][j] - ta[i1] * R[i2][j]) > ra + rb + margin) return true;
    }
  return false;
}

void install() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int i = 0; i < mjNGEOMTYPES; ++i)
      for (int j = 0; j < mjNGEOMTYPES; ++j) g_original[i][j] = mjCOLLISIONFUNC[i][j];
    // Sphere and capsule pairs among themselves are a few lines of arithmetic already.
    const int costly[] = {mjGEOM_ELLIPSOID, mjGEOM_CYLINDER, mjGEOM_BOX};
    const int types[] = {mjGEOM_SPHERE, mjGEOM_CAPSULE, mjGEOM_ELLIPSOID, mjGEOM_CYLINDER, mjGEOM_BOX};
    for (int c : costly)
      for (int t : types) {
        const int lo = c < t ? c : t, hi = c < t ? t : c;  // the table is filled for type1 <= type2
        if (g_original[lo][hi] != nullptr) mjCOLLISIONFUNC[lo][hi] = prefiltered;
      }
  });
}

mjfCollision original(int type1, int type2) {
  mjfCollision f = g_original[type1][type2];
  return f != nullptr ? f : mjCOLLISIONFUNC[type1][type2];
}

}  // namespace densereward::mujoco_prefilter
