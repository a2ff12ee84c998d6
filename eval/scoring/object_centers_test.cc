#include "eval/scoring/object_centers.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "render/mesh_io.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;

TEST(ObjectCenters, ParsesLinesAndRejectsBadOnes) {
  const auto centers = ParseObjectCenters("# c\nref 3 1 2 3.5\r\nref\t4\t0 0 0\n", "c.txt");
  ASSERT_TRUE(centers.ok()) << centers.message();
  EXPECT_EQ(centers->at({"ref", 3}), Eigen::Vector3d(1, 2, 3.5));
  EXPECT_THAT(ParseObjectCenters("ref 3 1 2\n", "c.txt").message(),
              HasSubstr("c.txt:1: 4 columns, expected `scan_id instance_id cx cy cz`"));
  EXPECT_THAT(ParseObjectCenters("ref 3 1 2 x\n", "c.txt").message(),
              HasSubstr("c.txt:1: \"x\" is not a finite number"));
  EXPECT_THAT(ParseObjectCenters("ref 3 1 2 3\nref 3 1 2 3\n", "c.txt").message(),
              HasSubstr("c.txt:2: scan \"ref\" instance 3 already has a centre on line 1"));
  testing::TempDir dir;
  ASSERT_TRUE(WriteObjectCenters(dir / "c.txt", *centers).ok());
  const auto back = ReadObjectCenters(dir / "c.txt");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, *centers);
}

TEST(ObjectCenters, BoundingBoxCentresFromLabelsPly) {
  Mesh mesh;
  // Instance 5: three vertices spanning x 0..2, y 0..1, z 0..4 -> centre (1, 0.5, 2); the extra
  // vertex near one corner does not pull the box centre. Instance 0 is ignored.
  mesh.vertices = {{0, 0, 0}, {2, 1, 4}, {0.1f, 0.1f, 0.1f}, {9, 9, 9}, {1, 1, 1}, {3, 1, 1}};
  mesh.triangles = {{0, 1, 2}, {3, 4, 5}};
  mesh.vertex_instance_ids = {5, 5, 5, 0, 7, 7};
  mesh.vertex_class_ids = {1, 1, 1, 0, 2, 2};
  testing::TempDir dir;
  ASSERT_TRUE(WritePly(mesh, dir / "labels.ply", /*binary=*/true).ok());
  const auto centers = CentersFromLabelsPly(dir / "labels.ply");
  ASSERT_TRUE(centers.ok()) << centers.message();
  ASSERT_EQ(centers->size(), 2u);
  EXPECT_TRUE(centers->at(5).isApprox(Eigen::Vector3d(1, 0.5, 2)));
  EXPECT_TRUE(centers->at(7).isApprox(Eigen::Vector3d(2, 1, 1)));
  EXPECT_FALSE(CentersFromLabelsPly(dir / "missing.ply").ok());
}

}  // namespace
}  // namespace rio10
