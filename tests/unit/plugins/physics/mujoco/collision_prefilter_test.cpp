// The bounding-box test in front of MuJoCo's narrow phase (plugins/physics/mujoco/
// collision_prefilter.h) skips only pairs MuJoCo's own pair functions find no contact in.
#include <gtest/gtest.h>

#include <random>
#include <sstream>
#include <string>
#include <utility>

#include "collision_prefilter.h"
#include "mjcf_builder.h"

namespace densereward {
namespace {

// Geoms of every wrapped type on mocap bodies, placed at random around the origin: MuJoCo's pair
// function for each pair against the prefilter's verdict, with and without a margin.
TEST(MujocoPrefilter, SkipsOnlyPairsWithoutContact) {
  const char* types[] = {"sphere", "capsule", "ellipsoid", "cylinder", "box"};
  const char* sizes[] = {"0.03", "0.02 0.05", "0.03 0.05 0.02", "0.04 0.06", "0.05 0.02 0.04"};
  std::ostringstream xml;
  xml << "<mujoco><worldbody>";
  const int copies = 2;
  for (int c = 0; c < copies; ++c)
    for (int t = 0; t < 5; ++t)
      xml << "<body mocap=\"true\"><geom type=\"" << types[t] << "\" size=\"" << sizes[t] << "\"/></body>";
  xml << "</worldbody></mujoco>";
  Result<mjModel*> compiled = mjcf::compile(xml.str());
  ASSERT_TRUE(compiled.is_ok()) << compiled.message();
  mjModel* m = *compiled;
  mjData* d = mj_makeData(m);
  mujoco_prefilter::install();

  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(-0.12, 0.12), unit(-1.0, 1.0);
  int pairs = 0, skipped = 0, contacts = 0;
  mjContact con[mjMAXCONPAIR];
  for (int trial = 0; trial < 400; ++trial) {
    for (int b = 0; b < m->nmocap; ++b) {
      double q[4] = {unit(rng), unit(rng), unit(rng), unit(rng)};
      mju_normalize4(q);
      for (int k = 0; k < 3; ++k) d->mocap_pos[3 * b + k] = pos(rng);
      for (int k = 0; k < 4; ++k) d->mocap_quat[4 * b + k] = q[k];
    }
    mj_kinematics(m, d);
    for (int g1 = 0; g1 < m->ngeom; ++g1)
      for (int g2 = g1 + 1; g2 < m->ngeom; ++g2) {
        int a = g1, b = g2;
        if (m->geom_type[a] > m->geom_type[b]) std::swap(a, b);  // MuJoCo's table wants type1 <= type2
        const mjfCollision original = mujoco_prefilter::original(m->geom_type[a], m->geom_type[b]);
        if (original == nullptr) continue;
        for (const mjtNum margin : {0.0, 0.01}) {
          const int n = original(m, d, con, a, b, margin);
          ++pairs;
          contacts += n > 0;
          if (mujoco_prefilter::separated(m, d, a, b, margin)) {
            ++skipped;
            EXPECT_EQ(n, 0) << "geoms " << a << " and " << b << " (types " << m->geom_type[a] << ", "
                            << m->geom_type[b] << ") touch but were judged apart, margin " << margin;
          }
          // What the wrapped table entry answers is the original's answer.
          EXPECT_EQ(mjCOLLISIONFUNC[m->geom_type[a]][m->geom_type[b]](m, d, con, a, b, margin), n);
        }
      }
  }
  // Neither vacuous nor blind: many pairs touch, and most that do not are skipped.
  EXPECT_GT(contacts, pairs / 10) << pairs << " pairs";
  EXPECT_GT(skipped, (pairs - contacts) / 2) << pairs << " pairs, " << contacts << " in contact";
  mj_deleteData(d);
  mj_deleteModel(m);
}

}  // namespace
}  // namespace densereward
