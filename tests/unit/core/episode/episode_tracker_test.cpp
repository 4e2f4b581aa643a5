// The episode tracker on synthetic state sequences: no engine, only the samples a runner would
// hand it. Each test states what a boundary means and checks it just below and just above its
// threshold.
#include "core/episode/episode_tracker.h"
#include "core/episode/task_outcome.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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
  TrackerTest() : tracker_(TrackerThresholds{}, ProgressWeights{}, start()) {}

  static TrackerStart start() {
    TrackerStart s;
    s.object_position = kObject;
    s.ee_object_distance = 0.4;
    s.object_half_height = kHalfHeight;
    return s;
  }
  // The hand at `ee`, the object at `obj`, `fingers` finger links on it, the gripper measuring
  // `opening`, commanded closed (0) when `squeeze`, else to where it is.
  static StateSample at(const Vec3& ee, const Vec3& obj, int fingers, double opening = 0.08, bool squeeze = false) {
    StateSample s;
    s.ee_position = ee;
    s.object_position = obj;
    s.container_position = kContainer;
    s.finger_contacts = fingers;
    s.gripper_opening = opening;
    s.gripper_command = squeeze ? 0.0 : opening;
    s.object_on_table = obj.z() <= kObject.z() + 1e-9;
    return s;
  }
  // Gripped: both fingers on the object, the gripper squeezing it at 5 cm.
  static StateSample gripped(const Vec3& ee, const Vec3& obj) { return at(ee, obj, 2, 0.05, true); }
  // The object gripped where it rests, the TCP 5 cm above its centre (as lift_to carries it).
  void grip_at_rest() { feed(gripped(kObject + Vec3(0, 0, 0.05), kObject)); }
  void feed(const StateSample& s) {
    tracker_.update(s, [&](const char* type, const std::string&) {
      rec_.events.push_back(type);
      rec_.phase_at_event.push_back(tracker_.phase());
    });
  }
  // A held object lifted to `z` (TCP 5 cm above it).
  void lift_to(double z) { feed(gripped(Vec3(kObject.x(), kObject.y(), z + 0.05), Vec3(kObject.x(), kObject.y(), z))); }

  EpisodeTracker tracker_;
  Recorder rec_;
};

// The task outcomes MPC reports (core/episode/task_outcome.h), fed as the runner feeds them: a
// scripted grasp, lift and place gives contact, grasp, lift and placed; a miss (the hand closing
// in the air beside the object) gives none; a push with open fingers gives contact at most.
TEST_F(TrackerTest, TaskOutcomesCountOnlyWhatTheEpisodeDid) {
  TaskOutcome outcome;
  auto step = [&](const StateSample& s) {
    feed(s);
    outcome.update(tracker_, s, kObject.z());
  };
  for (int i = 0; i <= 10; ++i) step(at(kObject + Vec3(0, 0, 0.4 - 0.04 * i), kObject, 0));
  step(at(kObject, kObject, 2, 0.06));
  EXPECT_TRUE(outcome.contact);
  EXPECT_FALSE(outcome.grasp);
  step(gripped(kObject + Vec3(0, 0, 0.05), kObject));
  EXPECT_TRUE(outcome.grasp);
  for (int i = 1; i <= 4; ++i) {
    const Vec3 obj(kObject.x(), kObject.y(), kObject.z() + 0.012 * i);  // up to 4.8 cm: not yet a lift
    step(gripped(obj + Vec3(0, 0, 0.05), obj));
  }
  EXPECT_FALSE(outcome.lift);
  const double top = kObject.z() + 0.12;
  for (double y = 0.0; y < kContainer.y(); y += 0.03) {
    const Vec3 obj(kObject.x(), y, top);
    step(gripped(obj + Vec3(0, 0, 0.05), obj));
  }
  EXPECT_TRUE(outcome.lift);
  EXPECT_FALSE(outcome.placed);
  const double rest = kContainer.z() + kHalfHeight;
  step(gripped(Vec3(kObject.x(), kContainer.y(), rest + 0.05), Vec3(kObject.x(), kContainer.y(), rest)));
  StateSample open = at(Vec3(kObject.x(), kContainer.y(), rest + 0.05), Vec3(kObject.x(), kContainer.y(), rest), 0);
  open.releasing = true;
  step(open);
  EXPECT_TRUE(outcome.placed);

  // A miss: the hand closes 6 cm beside the object, never touching it.
  EpisodeTracker missed(TrackerThresholds{}, ProgressWeights{}, start());
  TaskOutcome miss;
  for (double opening : {0.08, 0.04, 0.0}) {
    const StateSample s = at(kObject + Vec3(0.06, 0, 0), kObject, 0, opening, true);
    missed.update(s, [](const char*, const std::string&) {});
    miss.update(missed, s, kObject.z());
  }
  EXPECT_FALSE(miss.contact || miss.grasp || miss.lift || miss.placed);

  // A push: one open finger shoves the object 20 cm along the table.
  EpisodeTracker pushed(TrackerThresholds{}, ProgressWeights{}, start());
  TaskOutcome push;
  for (int i = 0; i <= 10; ++i) {
    const Vec3 obj = kObject + Vec3(0, 0.02 * i, 0);
    const StateSample s = at(obj + Vec3(0, -0.04, 0), obj, 1);
    pushed.update(s, [](const char*, const std::string&) {});
    push.update(pushed, s, kObject.z());
  }
  EXPECT_TRUE(push.contact);
  EXPECT_FALSE(push.grasp || push.lift || push.placed);
}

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
  // Open, one finger: a quarter of Grasp's 0.1.
  EXPECT_NEAR(tracker_.progress(), 0.2 + 0.1 * 0.25, 1e-12);
  // Both fingers on it, the gripper still open: the touch share, no more.
  feed(at(kObject, kObject, 2, 0.05));
  EXPECT_NEAR(tracker_.progress(), ProgressWeights{}.touch_share(), 1e-12);
  EXPECT_FALSE(tracker_.gripping());
  // Commanded just under the grip_squeeze below where it is: not squeezing yet.
  StateSample barely = at(kObject, kObject, 2, 0.05);
  barely.gripper_command = 0.05 - TrackerThresholds{}.grip_squeeze * 0.9;
  feed(barely);
  EXPECT_FALSE(tracker_.gripping());
  // Squeezing with both fingers: a grip, all of Grasp.
  feed(gripped(kObject, kObject));
  EXPECT_TRUE(tracker_.gripping());
  EXPECT_NEAR(tracker_.progress(), 0.3, 1e-12);
}

TEST_F(TrackerTest, LiftNeedsAGripTheTableLeftAndTheRiseThreshold) {
  grip_at_rest();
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
  step(gripped(kObject + Vec3(0, 0, 0.05), kObject));
  const double top = kObject.z() + 0.12;
  for (int i = 1; i <= 10; ++i) {
    lift_to(kObject.z() + 0.012 * i);
    progress.push_back(tracker_.progress());
  }
  EXPECT_EQ(tracker_.phase(), Phase::kLift);
  // Transport: 1.9 cm is not yet Move; 2.1 cm is.
  auto carried = [&](double y, double z) { return gripped(Vec3(kObject.x(), y, z + 0.05), Vec3(kObject.x(), y, z)); };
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
  // A slow gripper (robosuite's Panda takes 8 frames): opened on the object, both fingers still on
  // it for a few samples. The release is under way, so the progress holds.
  for (int i = 0; i < 3; ++i) {
    StateSample opening = at(Vec3(kObject.x(), kContainer.y(), rest + 0.05), Vec3(kObject.x(), kContainer.y(), rest), 2,
                             0.05 + 0.005 * i);
    opening.gripper_command = 0.08;
    opening.releasing = true;
    step(opening);
    EXPECT_FALSE(tracker_.released());
  }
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
  grip_at_rest();
  lift_to(kObject.z() + 0.1);
  const double beside = kContainer.x() + TrackerThresholds{}.container_radius + 0.08;
  feed(gripped(Vec3(beside, kContainer.y(), 0.15), Vec3(beside, kContainer.y(), 0.1)));
  StateSample open = at(Vec3(beside, kContainer.y(), 0.08), Vec3(beside, kContainer.y(), kObject.z()), 0);
  open.releasing = true;
  feed(open);
  const std::vector<std::string> expected{events::kContact, events::kLiftOff, events::kMoveStart, events::kReleaseAway};
  EXPECT_EQ(rec_.events, expected);
  EXPECT_EQ(tracker_.phase(), Phase::kMove);
  EXPECT_TRUE(tracker_.released());
}

TEST_F(TrackerTest, DropIsLosingTheObjectAfterLiftOffBeforeTheRelease) {
  grip_at_rest();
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
  grip_at_rest();
  const double top = kObject.z() + 0.12;
  lift_to(top);
  auto carried = [&](double y) { return gripped(Vec3(kObject.x(), y, top + 0.05), Vec3(kObject.x(), y, top)); };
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
  EXPECT_DOUBLE_EQ(after_drop, 0.2) << "dropped, the object is worth what no finger on it is: Grasp's start";
}

// The shortcuts an optimiser finds earn no more than reaching and touching: the open hand
// sweeping the object across the table onto the container, a bump that throws it up off the table
// against a finger, and a hand closed on nothing pushing it.
TEST_F(TrackerTest, PushingTippingAndBumpingEarnAtMostTheTouchShare) {
  const double touch = ProgressWeights{}.touch_share();
  double most = 0;
  for (int i = 0; i <= 30; ++i) {  // swept 30 cm along y to the container, both fingers on it, open
    const Vec3 obj = kObject + Vec3(0, 0.01 * i, 0);
    feed(at(obj + Vec3(0, -0.03, 0.02), obj, i % 3 == 0 ? 1 : 2));
    most = std::max(most, tracker_.progress());
  }
  // The object between the open fingers forces them wider than the hand opens (commanded open).
  for (int i = 0; i < 5; ++i) {
    StateSample wide = at(kObject + Vec3(0, 0.3, 0.02), kObject + Vec3(0, 0.3, 0), 2, 0.0827);
    wide.gripper_command = start().max_opening;
    feed(wide);
    most = std::max(most, tracker_.progress());
  }
  EXPECT_FALSE(tracker_.gripping());
  // Thrown up 3 cm off the table against one finger, the hand open.
  feed(at(kObject + Vec3(0, 0.3, 0.05), kObject + Vec3(0, 0.3, 0.03), 1));
  most = std::max(most, tracker_.progress());
  // The hand closed on nothing (fully shut, no squeeze left) pushing it on.
  for (int i = 0; i < 5; ++i) {
    const Vec3 obj = kObject + Vec3(0.01 * i, 0.3, 0);
    feed(at(obj + Vec3(-0.03, 0, 0.02), obj, 2, 0.0, true));
    most = std::max(most, tracker_.progress());
  }
  EXPECT_LE(most, touch + 1e-12);
  EXPECT_EQ(tracker_.phase(), Phase::kGrasp);
  EXPECT_EQ(rec_.events, std::vector<std::string>{events::kContact}) << "no lift_off, no move_start";
}

// Holding is a grip that carries the object: squeezed and lifted it is held, also while the hand
// turns with it; a finger's contact flickering off keeps it; the object sliding out of the hand,
// or dragged over the table, is not held, and the progress falls back to the grasp's.
TEST_F(TrackerTest, HoldingIsAGripThatCarriesTheObject) {
  feed(gripped(kObject, kObject + Vec3(0, 0, -0.01)));
  EXPECT_TRUE(tracker_.gripping());
  EXPECT_FALSE(tracker_.holding()) << "on the table";
  // Dragged 3 cm over the table in the grip: no lift.
  feed(gripped(kObject + Vec3(0.03, 0, 0), kObject + Vec3(0.03, 0, -0.01)));
  EXPECT_EQ(tracker_.phase(), Phase::kGrasp);
  // Lifted 6 cm with the hand turned 90 degrees about its vertical: the object turned with it.
  const Quat turned(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()));
  StateSample up = gripped(kObject + Vec3(0.03, 0, 0.06), kObject + Vec3(0.03, 0, 0.05));
  up.ee_orientation = turned;
  feed(up);
  EXPECT_TRUE(tracker_.holding());
  EXPECT_EQ(tracker_.phase(), Phase::kLift);
  const double lifted = tracker_.progress();
  EXPECT_GT(lifted, 0.3);
  // One finger's contact off for a sample: still held.
  StateSample flicker = up;
  flicker.finger_contacts = 1;
  feed(flicker);
  EXPECT_TRUE(tracker_.holding());
  EXPECT_NEAR(tracker_.progress(), lifted, 1e-12);
  // Sliding down out of the fingers, just within and just beyond grip_slip.
  const double slip = TrackerThresholds{}.grip_slip;
  StateSample sliding = up;
  sliding.object_position.z() -= slip * 0.9;
  feed(sliding);
  EXPECT_TRUE(tracker_.holding());
  sliding.object_position.z() = up.object_position.z() - slip * 1.1;
  feed(sliding);
  EXPECT_FALSE(tracker_.holding());
  EXPECT_NEAR(tracker_.progress(), 0.3, 1e-12) << "a grip, no longer carrying it: Grasp's share";
  // The squeeze let go: no grip at all; the touching fingers are all it is worth.
  StateSample loose = sliding;
  loose.gripper_command = loose.gripper_opening;
  feed(loose);
  EXPECT_FALSE(tracker_.gripping());
  EXPECT_NEAR(tracker_.progress(), ProgressWeights{}.touch_share(), 1e-12);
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
