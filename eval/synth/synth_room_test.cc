#include "eval/synth/synth_room.h"

#include <gtest/gtest.h>

#include <map>
#include <string>

#include "eval/synth/synth_random.h"
#include "eval/synth/synth_rescan.h"
#include "eval/synth/synth_trajectory.h"

namespace rio10 {
namespace {

TEST(SynthRandom, IsTheSameSequenceForASeedAndInRange) {
  SynthRng a(42), b(42);
  for (int i = 0; i < 1000; ++i) {
    const double u = a.Uniform01();
    ASSERT_EQ(u, b.Uniform01());
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const int k = a.UniformInt(3, 5);
    ASSERT_EQ(k, b.UniformInt(3, 5));
    ASSERT_TRUE(k >= 3 && k <= 5);
  }
  // The raw engine is std::mt19937_64, whose 10000th output the standard fixes.
  std::mt19937_64 engine(5489u);
  engine.discard(9999);
  EXPECT_EQ(engine(), 9981545732273789042ull);
}

TEST(SynthRoom, IsDeterministicAndKeepsFurnitureInsideAndOffTheWalk) {
  const SynthRoom a = MakeSynthRoom(1, 11), b = MakeSynthRoom(1, 11);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].local.vertices, b.objects[i].local.vertices);
    EXPECT_TRUE(a.objects[i].world_from_object.isApprox(b.objects[i].world_from_object, 0));
  }
  EXPECT_EQ(a.atlas.image.pixels, b.atlas.image.pixels);
  std::map<std::string, int> count;
  for (const SynthObject& o : a.objects) {
    ++count[o.label];
    EXPECT_EQ(o.instance_id, static_cast<int>(&o - a.objects.data()) + 1);
    if (o.structure || o.support_id != 1 || o.label == "rug") continue;
    EXPECT_TRUE(InsideRoom(a, Footprint(o, o.world_from_object))) << o.label;
    EXPECT_TRUE(ClearOfWalk(a, o, o.world_from_object, 0.1)) << o.label;
  }
  EXPECT_EQ(count["floor"], 1);
  EXPECT_EQ(count["wall"], 4);
  EXPECT_EQ(count["bed"], 1);
  EXPECT_EQ(count["blanket"], 1);
  EXPECT_GE(count["chair"], 2);
  EXPECT_GE(count["pillow"], 2);
}

TEST(SynthRescan, ReferenceIsTheRoomAndRescansChangeOnlyMovableObjects) {
  const SynthRoom room = MakeSynthRoom(2, 5);
  const SynthScan reference = MakeSynthScan(room, 1, 5);
  for (std::size_t i = 0; i < room.objects.size(); ++i) {
    EXPECT_EQ(reference.objects[i].present, room.objects[i].in_reference);
    EXPECT_TRUE(
        reference.objects[i].world_from_object.isApprox(room.objects[i].world_from_object, 0));
  }
  int changes = 0;
  for (int scan = 2; scan <= 4; ++scan) {
    const SynthScan s = MakeSynthScan(room, scan, 5);
    EXPECT_NE(s.color_gain[0], 1.0);
    for (std::size_t i = 0; i < room.objects.size(); ++i) {
      const bool moved =
          !RescanFromReference(reference, s, i).isApprox(Eigen::Isometry3d::Identity(), 1e-12);
      const bool presence = s.objects[i].present != reference.objects[i].present;
      if (!room.objects[i].movable) {
        EXPECT_FALSE(moved || presence) << room.objects[i].label;
      }
      changes += moved + presence;
    }
  }
  EXPECT_GT(changes, 3);
}

TEST(SynthRoom, ViewSpotsHaveCorridorsThatStayFreeInEveryScan) {
  for (int scene = 1; scene <= 3; ++scene) {
    const SynthRoom room = MakeSynthRoom(scene, 1);
    std::map<SynthViewSpot::Kind, int> kinds;
    for (const SynthViewSpot& spot : room.view_spots) {
      ++kinds[spot.kind];
      Eigen::AlignedBox2d grown = spot.corridor;
      grown.extend(grown.min() - Eigen::Vector2d::Constant(0.01));
      grown.extend(grown.max() + Eigen::Vector2d::Constant(0.01));
      EXPECT_TRUE(grown.contains(spot.camera_m.head<2>())) << scene;
      EXPECT_TRUE(Eigen::AlignedBox2d(Eigen::Vector2d(-1e-9, -1e-9),
                                      Eigen::Vector2d(room.size_x_m + 1e-9, room.size_y_m + 1e-9))
                      .contains(spot.corridor))
          << scene;
    }
    EXPECT_EQ(kinds[SynthViewSpot::Kind::kPlainWall], 1) << scene;
    EXPECT_EQ(kinds[SynthViewSpot::Kind::kChange], 1) << scene;
    EXPECT_LE(kinds[SynthViewSpot::Kind::kCloseUp], 2) << scene;
    for (int scan = 1; scan <= 4; ++scan) {
      const SynthScan s = MakeSynthScan(room, scan, 1);
      for (std::size_t i = 0; i < room.objects.size(); ++i) {
        const SynthObject& o = room.objects[i];
        if (!s.objects[i].present || o.structure || o.support_id != 1 || o.label == "rug") {
          continue;
        }
        const Eigen::AlignedBox2d box = Footprint(o, s.objects[i].world_from_object);
        for (const SynthViewSpot& spot : room.view_spots) {
          // Only the wardrobe stands in its own corridor, and only in the reference scan.
          const bool own = o.relocatable && spot.kind == SynthViewSpot::Kind::kChange;
          if (own && scan == 1) continue;
          EXPECT_FALSE(spot.corridor.intersects(box))
              << scene << " scan " << scan << " " << o.label;
        }
        if (o.relocatable && scan > 1) {
          // Moved far, or gone.
          EXPECT_GT(
              (s.objects[i].world_from_object.translation() - o.world_from_object.translation())
                  .norm(),
              1.5);
        }
      }
    }
  }
}

TEST(SynthTrajectory, CameraLooksAlongItsZAxisWithYDown) {
  const Eigen::Matrix3d r = CameraRotation(0, 0, 0).toRotationMatrix();
  EXPECT_TRUE(r.col(2).isApprox(Eigen::Vector3d::UnitX()));   // looks along +X
  EXPECT_TRUE(r.col(1).isApprox(-Eigen::Vector3d::UnitZ()));  // image down = world down
  EXPECT_TRUE(r.col(0).isApprox(-Eigen::Vector3d::UnitY()));  // right of +X is -Y
  const Eigen::Vector3d forward = CameraRotation(0.5, -0.3, 0.05) * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(std::asin(forward.z()), -0.3, 1e-12);
}

TEST(SynthTrajectory, WalksSmoothlyAtHandHeightInsideTheFreeArea) {
  const SynthRoom room = MakeSynthRoom(1, 3);
  const std::vector<SynthFrame> path = MakeSynthTrajectory(room, 2, 120, 3);
  ASSERT_EQ(path.size(), 120u);
  int blurred = 0;
  for (std::size_t k = 0; k < path.size(); ++k) {
    const Eigen::Vector3d c = path[k].world_from_cam.translation;
    EXPECT_GE(c.z(), 1.2);
    EXPECT_LE(c.z(), 1.7);
    // On the walk or in the corridor to a view spot (both free of furniture in every scan).
    const Eigen::Vector2d d = (c.head<2>() - room.walk_center_m).cwiseQuotient(room.walk_radii_m);
    bool in_corridor = false;
    for (const SynthViewSpot& spot : room.view_spots) {
      Eigen::AlignedBox2d grown = spot.corridor;
      grown.extend(grown.min() - Eigen::Vector2d::Constant(0.1));
      grown.extend(grown.max() + Eigen::Vector2d::Constant(0.1));
      in_corridor = in_corridor || grown.contains(c.head<2>());
    }
    EXPECT_TRUE(d.norm() <= 1.06 || in_corridor) << k << ": " << c.transpose();
    blurred += path[k].blur_length_px > 0;
    if (k == 0) continue;
    const Pose& a = path[k - 1].world_from_cam;
    const Pose& b = path[k].world_from_cam;
    EXPECT_LT((a.translation - b.translation).norm(), 0.25) << k;
    EXPECT_LT(a.rotation.angularDistance(b.rotation), 0.35) << k;
  }
  EXPECT_GT(blurred, 0);
  EXPECT_LT(blurred, 60);
}

}  // namespace
}  // namespace rio10
