// The physical plausibility check (core/episode/plausibility.h) on synthetic motions: what real
// scenes do (rest, free fall and landing, a push by the robot) passes; what only an engine fault
// does (energy from nowhere, a teleport, a spin or speed beyond the limits, deep penetration) is
// rejected with its stable key and the numbers in the detail.
#include "core/episode/plausibility.h"

#include <gtest/gtest.h>

#include <cmath>

namespace densereward {
namespace {

constexpr double kDt = 0.01;

Pose at(double x, double y, double z) {
  Pose p = Pose::Identity();
  p.translation() = Vec3(x, y, z);
  return p;
}

// Samples a motion z(t) (x, y fixed) at the control rate; returns the first violation.
template <class Z>
std::optional<Implausible> run(PlausibilityCheck& c, double t0, double t1, Z z, bool contact = false,
                               double penetration = 0) {
  for (double t = t0; t <= t1 + 1e-9; t += kDt)
    if (auto bad = c.sample(t, at(0.1, 0.2, z(t)), contact, penetration)) return bad;
  return std::nullopt;
}

TEST(Plausibility, RestFallAndLandingPass) {
  PlausibilityCheck c{PlausibilityLimits{}};
  // Held at rest 0.3 m above the table, dropped at t = 1, lands at about t = 1.25 and stays.
  const auto fall = [](double t) { return t < 1 ? 1.1 : std::max(0.8, 1.1 - 0.5 * 9.81 * (t - 1) * (t - 1)); };
  EXPECT_FALSE(run(c, 0, 3, fall));
}

TEST(Plausibility, EnergyFromNowhereIsAFaultButTheRobotMayGiveIt) {
  // A resting object launched upwards at 3 m/s (slower than the speed limit): energy it could not
  // have gained with no robot link on it.
  const auto launch = [](double t) { return t < 1 ? 0.8 : 0.8 + 3 * (t - 1) - 0.5 * 9.81 * (t - 1) * (t - 1); };
  PlausibilityCheck c{PlausibilityLimits{}};
  const auto bad = run(c, 0, 1.5, launch);
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->key, implausible::kEnergy);
  EXPECT_NE(bad->detail.find("J/kg gained (limit 0.5 J/kg)"), std::string::npos) << bad->detail;
  EXPECT_NE(bad->detail.find("at t = 1.01 s"), std::string::npos) << bad->detail;
  // The same motion while the hand holds it: the robot lifts it.
  PlausibilityCheck held{PlausibilityLimits{}};
  EXPECT_FALSE(run(held, 0, 1.5, launch, true));
  // And after the hand lets go the count starts from where it was released: a toss is no fault.
  PlausibilityCheck tossed{PlausibilityLimits{}};
  EXPECT_FALSE(run(tossed, 0, 1.05, launch, true));
  EXPECT_FALSE(run(tossed, 1.06, 1.3, launch, false));
}

TEST(Plausibility, SpeedSpinAndPenetrationBeyondTheirLimits) {
  PlausibilityLimits l;
  {
    PlausibilityCheck c{l};
    const auto bad = run(c, 0, 1.2, [](double t) { return t < 1 ? 0.8 : 0.8 + 9 * (t - 1); });
    ASSERT_TRUE(bad);
    EXPECT_EQ(bad->key, implausible::kSpeed);
    EXPECT_NE(bad->detail.find("9 m/s (limit 6 m/s)"), std::string::npos) << bad->detail;
  }
  {
    PlausibilityCheck c{l};
    Pose p = at(0, 0, 0.8);
    ASSERT_FALSE(c.sample(0, p, false, 0));
    p.linear() = Eigen::AngleAxisd(2.0, Vec3::UnitZ()).toRotationMatrix();  // 2 rad in 10 ms: 200 rad/s
    const auto bad = c.sample(kDt, p, false, 0);
    ASSERT_TRUE(bad);
    EXPECT_EQ(bad->key, implausible::kAngularSpeed);
  }
  {
    PlausibilityCheck c{l};
    EXPECT_FALSE(run(c, 0, 0.1, [](double) { return 0.8; }, false, 0.015));  // a soft contact's few mm
    const auto bad = run(c, 0.11, 0.2, [](double) { return 0.8; }, false, 0.03);
    ASSERT_TRUE(bad);
    EXPECT_EQ(bad->key, implausible::kPenetration);
    EXPECT_NE(bad->detail.find("0.03 m deep"), std::string::npos) << bad->detail;
  }
  {
    l.max_acceleration = 100;  // a jump of 3 m/s in one step is 300 m/s^2
    PlausibilityCheck c{l};
    const auto bad = run(c, 0, 1.2, [](double t) { return t < 1 ? 0.8 : 0.8 + 3 * (t - 1); }, true);
    ASSERT_TRUE(bad);
    EXPECT_EQ(bad->key, implausible::kAcceleration);
  }
}

}  // namespace
}  // namespace densereward
