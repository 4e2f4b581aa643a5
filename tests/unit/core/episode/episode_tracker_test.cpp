// The episode tracker on synthetic state sequences: no engine, only the samples a runner would
// hand it. Each test states what a boundary means and checks it just below and just above its
// threshold.
#include "core/episode/episode_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

namespace densereward {
namespace {

const Vec3 kObject(0.5, 0.0, 0.03);      // where the object rests
const Vec3 kContainer(0.5, 0.3, 0.0);    // the container's origin
constexpr double kHalfHeight = 0.03;

struct Recorder {
  std::vector<std::string> events;
  std::vector<Phase> phase_at_event;  // the tracker's phase when the event was raised
};

class TrackerTest : public ::testing::Test {
 protected:
  TrackerTest() : tracker_(TrackerThresholds{}, ProgressWeights{}, start()) { tracker_.set_grasp_width(0.05); }

  static TrackerStart start() {
    TrackerStart s;
    s.object_position = kObject;
    s.ee_object_distance = 0.4;
    s.object_half_height = kHalfHeight;
    return s;
  }
  // The hand at `ee`, the object at `obj`, `fingers` finger links on it.
  static StateSample at(const Vec3& ee, const Vec3& obj, int fingers, double opening = 0.08) {
    StateSample s;
    s.ee_position = ee;
    s.object_position = obj;
    s.container_position = kContainer;
    s.finger_contacts = fingers;
    s.gripper_opening = opening;
    s.object_on_table = obj.z() <= kObject.z() + 1e-9;
    return s;
  }
  void feed(const StateSample& s) {
    tracker_.update(s, [&](const char* type, const std::string&) {
      rec_.events.push_back(type);
      rec_.phase_at_event.push_back(tracker_.phase());
    });
  }
  // A held object lifted to `z` (TCP 5 cm above it).
  void lift_to(double z) {
    feed(at(Vec3(kObject.x(), kObject.y(), z + 0.05), Vec3(kObject.x(), kObject.y(), z), 2, 0.05));
  }

  EpisodeTracker tracker_;
  Recorder rec_;
};

TEST_F(TrackerTest, ReachProgressIsTheShareOfTheStartDistanceClosed) {
  feed(at(kObject + Vec3(0, 0, 0.4), kObject, 0));
  EXPECT_EQ(tracker_.phase(), Phase::kReach);
  EXPECT_DOUBLE_EQ(tracker_.progress(), 0.0);
  feed(at(kObject + Vec3(0, 0, 0.2), kObject, 0));
  EXPECT_NEAR(tracker_.progress(), 0.1, 1e-12);  // half of Reach's 0.2
  feed(at(kObject + Vec3(0, 0, 0.6), kObject, 0));
  EXPECT_DOUBLE_EQ(tracker_.progress(), 0.0);  // farther than at the start: none, never negative
  EXPECT_TRUE(rec_.events.empty());
}

TEST_F(TrackerTest, GraspStartsAtTheFirstFingerContact) {
  feed(at(kObject, kObject, 0));
  EXPECT_EQ(tracker_.phase(), Phase::kReach);
  feed(at(kObject, kObject, 1));
  EXPECT_EQ(tracker_.phase(), Phase::kGrasp);
  ASSERT_EQ(rec_.events, std::vector<std::string>{events::kContact});
  EXPECT_EQ(rec_.phase_at_event[0], Phase::kReach);  // the event is raised before its phase begins
  // Open (0.08 at contact), one finger: a quarter of Grasp's 0.1.
  EXPECT_NEAR(tracker_.progress(), 0.2 + 0.1 * 0.25, 1e-12);
  // Closed to the grasp width less the margin (0.04), both fingers: all of Grasp.
  feed(at(kObject, kObject, 2, 0.04));
  EXPECT_NEAR(tracker_.progress(), 0.3, 1e-12);
}

TEST_F(TrackerTest, LiftNeedsContactTheTableLeftAndTheRiseThreshold) {
  feed(at(kObject, kObject, 2, 0.05));
  const double rise = TrackerThresholds{}.lift_rise;
  lift_to(kObject.z() + rise * 0.9);
  EXPECT_EQ(tracker_.phase(), Phase::kGrasp) << "below lift_rise the object has not left the table";
  lift_to(kObject.z() + rise * 1.1);
  EXPECT_EQ(tracker_.phase(), Phase::kLift);
  EXPECT_EQ(rec_.events.back(), events::kLiftOff);
  lift_to(kObject.z() + 0.06);  // half of lift_height
  EXPECT_NEAR(tracker_.progress(), 0.3 + 0.15 * 0.5, 1e-12);
}

TEST_F(TrackerTest, NoLiftWithoutAFingerOnTheObject) {
  feed(at(kObject, kObject, 1));
  // The object knocked up off the table with no finger on it (a collision's bounce).
  feed(at(kObject + Vec3(0, 0, 0.2), kObject + Vec3(0, 0, 0.05), 0));
  EXPECT_EQ(tracker_.phase(), Phase::kGrasp);
}

// A complete pick and place: the events in order, each phase at its boundary, progress never
// falling, and 1.0 once the object lies in the container with the gripper open.
TEST_F(TrackerTest, SuccessfulEpisodeRunsThroughEveryPhase) {
  std::vector<double> progress;
  auto step = [&](const StateSample& s) {
    feed(s);
    progress.push_back(tracker_.progress());
  };
  for (int i = 0; i <= 10; ++i) step(at(kObject + Vec3(0, 0, 0.4 - 0.04 * i), kObject, 0));
  step(at(kObject, kObject, 2, 0.06));
  step(at(kObject, kObject, 2, 0.05));
  const double top = kObject.z() + 0.12;
  for (int i = 1; i <= 10; ++i) {
    lift_to(kObject.z() + 0.012 * i);
    progress.push_back(tracker_.progress());
  }
  EXPECT_EQ(tracker_.phase(), Phase::kLift);
  // Transport: 1.9 cm is not yet Move; 2.1 cm is.
  auto carried = [&](double y, double z) {
    return at(Vec3(kObject.x(), y, z + 0.05), Vec3(kObject.x(), y, z), 2, 0.05);
  };
  step(carried(0.019, top));
  EXPECT_EQ(tracker_.phase(), Phase::kLift);
  step(carried(0.021, top));
  EXPECT_EQ(tracker_.phase(), Phase::kMove);
  for (double y = 0.05; y < kContainer.y() - TrackerThresholds{}.d_place; y += 0.03) step(carried(y, top));
  EXPECT_EQ(tracker_.phase(), Phase::kMove);
  step(carried(kContainer.y() - 0.059, top));
  EXPECT_EQ(tracker_.phase(), Phase::kPlace);
  const double rest = kContainer.z() + kHalfHeight;
  step(carried(kContainer.y(), (top + rest) / 2));
  EXPECT_NEAR(tracker_.progress(), 0.85 + 0.15 * 0.8 * 0.5, 1e-9);
  step(carried(kContainer.y(), rest));
  // Released: the gripper opens, the fingers leave the object, which lies in the container.
  StateSample open = at(Vec3(kObject.x(), kContainer.y(), rest + 0.05), Vec3(kObject.x(), kContainer.y(), rest), 0);
  open.releasing = true;
  step(open);
  EXPECT_TRUE(tracker_.released());
  EXPECT_TRUE(tracker_.in_container(open));
  EXPECT_DOUBLE_EQ(tracker_.progress(), 1.0);
  const std::vector<std::string> expected{events::kContact, events::kLiftOff, events::kMoveStart, events::kPlaceEnter,
                                          events::kRelease};
  EXPECT_EQ(rec_.events, expected);
  for (size_t i = 1; i < progress.size(); ++i)
    EXPECT_GE(progress[i], progress[i - 1] - 1e-12) << "progress fell at sample " << i;
}

// The gripper opened beside the container (carried past it): `release_away`, not `release`; the
// object was let go on purpose, so it is no drop either, and the episode never entered Place.
TEST_F(TrackerTest, AReleaseAwayFromTheContainerIsItsOwnEvent) {
  feed(at(kObject, kObject, 2, 0.05));
  lift_to(kObject.z() + 0.1);
  const double beside = kContainer.x() + TrackerThresholds{}.container_radius + 0.08;
  feed(at(Vec3(beside, kContainer.y(), 0.15), Vec3(beside, kContainer.y(), 0.1), 2, 0.05));
  StateSample open = at(Vec3(beside, kContainer.y(), 0.08), Vec3(beside, kContainer.y(), kObject.z()), 0);
  open.releasing = true;
  feed(open);
  const std::vector<std::string> expected{events::kContact, events::kLiftOff, events::kMoveStart, events::kReleaseAway};
  EXPECT_EQ(rec_.events, expected);
  EXPECT_EQ(tracker_.phase(), Phase::kMove);
  EXPECT_TRUE(tracker_.released());
}

TEST_F(TrackerTest, DropIsLosingTheObjectAfterLiftOffBeforeTheRelease) {
  feed(at(kObject, kObject, 2, 0.05));
  lift_to(kObject.z() + 0.1);
  // Fingers off, but the object still within held_radius of the TCP: not yet a drop.
  feed(at(kObject + Vec3(0, 0, 0.15), kObject + Vec3(0, 0, 0.1 - 0.02), 0));
  EXPECT_EQ(rec_.events.back(), events::kLiftOff);
  feed(at(kObject + Vec3(0, 0, 0.15), kObject + Vec3(0, 0, 0.15 - TrackerThresholds{}.held_radius - 0.001), 0));
  EXPECT_EQ(rec_.events.back(), events::kDrop);
  feed(at(kObject + Vec3(0, 0, 0.15), kObject, 0));
  EXPECT_EQ(std::count(rec_.events.begin(), rec_.events.end(), std::string(events::kDrop)), 1);
}

// Phases follow the object: dropped during Move, it lies on the table while the hand travels on
// over the container; the episode stays in Move (no place_enter), its progress where the object is.
TEST_F(TrackerTest, AHandThatArrivesWithoutTheObjectDoesNotPlace) {
  feed(at(kObject, kObject, 2, 0.05));
  const double top = kObject.z() + 0.12;
  lift_to(top);
  auto carried = [&](double y) { return at(Vec3(kObject.x(), y, top + 0.05), Vec3(kObject.x(), y, top), 2, 0.05); };
  feed(carried(0.03));
  feed(carried(0.1));
  ASSERT_EQ(tracker_.phase(), Phase::kMove);
  const Vec3 lying(kObject.x(), 0.1, kObject.z());  // dropped at y = 0.1
  feed(at(Vec3(kObject.x(), 0.12, top + 0.05), lying, 0));
  ASSERT_EQ(rec_.events.back(), events::kDrop);
  const double after_drop = tracker_.progress();
  for (double y = 0.15; y <= kContainer.y() + 1e-9; y += 0.03) feed(at(Vec3(kObject.x(), y, top + 0.05), lying, 0));
  EXPECT_EQ(tracker_.phase(), Phase::kMove);
  EXPECT_EQ(std::count(rec_.events.begin(), rec_.events.end(), std::string(events::kPlaceEnter)), 0);
  EXPECT_NEAR(tracker_.progress(), after_drop, 1e-12) << "the object did not move";
  EXPECT_LT(tracker_.progress(), 0.85);
}

TEST_F(TrackerTest, CollisionsAreBracketedOncePerStretch) {
  StateSample s = at(kObject + Vec3(0, 0, 0.3), kObject, 0);
  feed(s);
  s.colliding = true;
  s.collision_detail = "panda_link7 / table";
  std::string detail;
  for (int i = 0; i < 3; ++i)
    tracker_.update(s, [&](const char* type, const std::string& d) {
      rec_.events.push_back(type);
      detail = d;
    });
  s.colliding = false;
  feed(s);
  EXPECT_EQ(rec_.events, (std::vector<std::string>{events::kCollision, events::kCollisionEnd}));
  EXPECT_EQ(detail, "panda_link7 / table");
}

TEST_F(TrackerTest, InContainerMeansInsideItsRadiusBelowItsHeightAndLetGo) {
  const TrackerThresholds t;
  auto obj = [&](double dx, double z, int fingers) { return at(Vec3::Zero(), kContainer + Vec3(dx, 0, z), fingers); };
  EXPECT_TRUE(tracker_.in_container(obj(t.container_radius - 0.001, 0.03, 0)));
  EXPECT_FALSE(tracker_.in_container(obj(t.container_radius + 0.001, 0.03, 0)));
  EXPECT_FALSE(tracker_.in_container(obj(0, t.container_height + 0.001, 0)));
  EXPECT_FALSE(tracker_.in_container(obj(0, 0.03, 1))) << "still in the hand";
}

TEST_F(TrackerTest, ReturnFollowsTheReleaseOnly) {
  StateSample s = at(kObject + Vec3(0, 0, 0.3), kObject, 0);
  s.returning = true;
  feed(s);
  EXPECT_EQ(tracker_.phase(), Phase::kReach);
}

}  // namespace
}  // namespace densereward
