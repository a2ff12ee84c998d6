#include "render/mesh_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "render/render_scene.h"
#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// Two triangles (a unit quad at z = 1), colours, ids, UVs and a 2x2 texture.
Mesh SmallMesh() {
  Mesh mesh;
  mesh.vertices = {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1.5f}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  mesh.corner_uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
  mesh.texture = ColorImage(2, 2);
  mesh.texture.at(0, 0) = {255, 0, 0};
  mesh.texture.at(1, 0) = {0, 255, 0};
  mesh.texture.at(0, 1) = {0, 0, 255};
  mesh.texture.at(1, 1) = {255, 255, 255};
  mesh.vertex_colors = {{10, 20, 30}, {40, 50, 60}, {70, 80, 90}, {200, 210, 220}};
  mesh.vertex_instance_ids = {3, 3, 7, 65535};
  mesh.vertex_class_ids = {1, 1, 300, 2};
  return mesh;
}

TEST(MeshIo, PlyRoundTripBinaryAndAscii) {
  TempDir dir;
  const Mesh mesh = SmallMesh();
  for (bool binary : {true, false}) {
    const auto path = dir / (binary ? "b.ply" : "a.ply");
    ASSERT_TRUE(WritePly(mesh, path, binary).ok());
    const std::string text = testing::ReadTextFile(path);
    EXPECT_THAT(text, HasSubstr(binary ? "format binary_little_endian 1.0" : "format ascii 1.0"));
    EXPECT_THAT(text, HasSubstr("property ushort objectId\nproperty ushort globalId\n"
                                "property uchar NYU40\nproperty uchar Eigen13\n"
                                "property uchar RIO27\n"));
    Expected<Mesh> back = ReadPlyMesh(path);
    ASSERT_TRUE(back.ok()) << back.message();
    EXPECT_EQ(back->vertices, mesh.vertices);
    EXPECT_EQ(back->triangles, mesh.triangles);
    EXPECT_EQ(back->vertex_colors, mesh.vertex_colors);
    EXPECT_EQ(back->vertex_instance_ids, mesh.vertex_instance_ids);
    EXPECT_EQ(back->vertex_class_ids, mesh.vertex_class_ids);
    EXPECT_TRUE(back->corner_uvs.empty());
  }
}

TEST(MeshIo, LabelsByNameIncludingExtraProperties) {
  TempDir dir;
  Mesh mesh = SmallMesh();
  PlyWriteOptions options;
  options.binary = true;
  options.extra_labels["NYU40"] = {5, 5, 9, 1};
  options.extra_labels["RIO27"] = {2, 2, 4, 0};
  ASSERT_TRUE(WritePly(mesh, dir / "labels.ply", options).ok());
  Expected<VertexLabels> labels = ReadPlyLabels(dir / "labels.ply", {"objectId", "NYU40"});
  ASSERT_TRUE(labels.ok()) << labels.message();
  EXPECT_EQ(labels->instance_ids, (std::vector<std::uint16_t>{3, 3, 7, 65535}));
  EXPECT_EQ(labels->class_ids, (std::vector<std::uint16_t>{5, 5, 9, 1}));
  EXPECT_EQ(labels->positions, mesh.vertices);
  Expected<VertexLabels> rio27 = ReadPlyLabels(dir / "labels.ply", {"RIO27", "globalId"});
  ASSERT_TRUE(rio27.ok()) << rio27.message();
  EXPECT_EQ(rio27->instance_ids, (std::vector<std::uint16_t>{2, 2, 4, 0}));
  EXPECT_EQ(rio27->class_ids, mesh.vertex_class_ids);
}

TEST(MeshIo, ReadsHandWrittenAsciiPlyWithOtherTypesAndQuads) {
  TempDir dir;
  // Real labels.ply-like header: double coordinates, extra properties in between, a quad face,
  // an unknown trailing element, CRLF line ends.
  WriteText(dir / "hand.ply",
            "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nelement vertex 4\r\n"
            "property double x\r\nproperty double y\r\nproperty double z\r\n"
            "property uchar red\r\nproperty uchar green\r\nproperty uchar blue\r\n"
            "property uchar alpha\r\nproperty int objectId\r\nproperty ushort globalId\r\n"
            "property uchar NYU40\r\nelement face 1\r\nproperty list uchar uint vertex_indices\r\n"
            "element extra 1\r\nproperty list int float stuff\r\nend_header\r\n"
            "0 0 0 1 2 3 255 4 40 1\r\n1 0 0 4 5 6 255 4 40 1\r\n1 1 0 7 8 9 255 5 41 2\r\n"
            "0 1 0 10 11 12 255 5 41 2\r\n4 0 1 2 3\r\n2 0.5 0.25\r\n");
  Expected<Mesh> mesh = ReadPlyMesh(dir / "hand.ply", {"objectId", "NYU40"});
  ASSERT_TRUE(mesh.ok()) << mesh.message();
  EXPECT_EQ(mesh->triangles, (std::vector<Eigen::Vector3i>{{0, 1, 2}, {0, 2, 3}}));
  EXPECT_EQ(mesh->vertex_colors[3], (Rgb8{10, 11, 12}));
  EXPECT_EQ(mesh->vertex_instance_ids, (std::vector<std::uint16_t>{4, 4, 5, 5}));
  EXPECT_EQ(mesh->vertex_class_ids, (std::vector<std::uint16_t>{1, 1, 2, 2}));
}

TEST(MeshIo, PlyErrorsNameTheFileAndTheProblem) {
  TempDir dir;
  const Mesh mesh = SmallMesh();
  ASSERT_TRUE(WritePly(mesh, dir / "good.ply", true).ok());
  const std::string good = testing::ReadTextFile(dir / "good.ply");

  WriteText(dir / "truncated.ply", good.substr(0, good.size() - 7));
  Expected<Mesh> truncated = ReadPlyMesh(dir / "truncated.ply");
  ASSERT_FALSE(truncated.ok());
  EXPECT_THAT(truncated.message(), HasSubstr("truncated.ply"));
  EXPECT_THAT(truncated.message(), HasSubstr("truncated binary body: face 1 of 2"));

  Expected<VertexLabels> missing = ReadPlyLabels(dir / "good.ply", {"instanceId", "globalId"});
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(missing.message(),
              HasSubstr("good.ply: element vertex has no property 'instanceId'"));
  EXPECT_THAT(missing.message(), HasSubstr("objectId globalId NYU40"));

  Mesh bad_index = mesh;
  bad_index.triangles[1] = {0, 2, 9};
  ASSERT_TRUE(WritePly(bad_index, dir / "index.ply", false).ok());
  Expected<Mesh> index = ReadPlyMesh(dir / "index.ply");
  ASSERT_FALSE(index.ok());
  EXPECT_THAT(index.message(), HasSubstr("index.ply: line 24: face 1 has vertex index 9 out of "
                                         "range (4 vertices)"));

  WriteText(dir / "word.ply",
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n0 zero 0\n");
  Expected<Mesh> word = ReadPlyMesh(dir / "word.ply");
  ASSERT_FALSE(word.ok());
  EXPECT_THAT(word.message(),
              HasSubstr("word.ply: line 8: expected a number for property 'y' of vertex 0, found "
                        "'zero'"));

  WriteText(dir / "big.ply", "ply\nformat binary_big_endian 1.0\nend_header\n");
  EXPECT_THAT(ReadPlyMesh(dir / "big.ply").message(), HasSubstr("unsupported format"));
  WriteText(dir / "noheader.ply", "ply\nformat ascii 1.0\nelement vertex 1\n");
  EXPECT_THAT(ReadPlyMesh(dir / "noheader.ply").message(), HasSubstr("no end_header"));
  WriteText(dir / "notply.ply", "OFF\n");
  EXPECT_THAT(ReadPlyMesh(dir / "notply.ply").message(), HasSubstr("not a PLY file"));
  EXPECT_THAT(ReadPlyMesh(dir / "absent.ply").message(), HasSubstr("absent.ply: no such file"));
  WriteText(dir / "bigid.ply",
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
            "property float z\nproperty int objectId\nend_header\n0 0 0 70000\n");
  EXPECT_THAT(ReadPlyMesh(dir / "bigid.ply").message(),
              HasSubstr("'objectId' value 70000.000000 is not an id"));
}

TEST(MeshIo, ObjRoundTripWithMtlAndTexture) {
  TempDir dir;
  const Mesh mesh = SmallMesh();
  ASSERT_TRUE(WriteObj(mesh, dir.path(), "mesh").ok());
  EXPECT_TRUE(std::filesystem::exists(dir / "mesh.refined.mtl"));
  EXPECT_TRUE(std::filesystem::exists(dir / "mesh.refined_0.png"));
  EXPECT_THAT(testing::ReadTextFile(dir / "mesh.refined.mtl"),
              HasSubstr("map_Kd mesh.refined_0.png"));
  Expected<Mesh> back = ReadMesh(dir / "mesh.obj");
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->vertices, mesh.vertices);
  EXPECT_EQ(back->triangles, mesh.triangles);
  EXPECT_EQ(back->corner_uvs, mesh.corner_uvs);
  EXPECT_EQ(back->texture.width, 2);
  EXPECT_EQ(back->texture.pixels, mesh.texture.pixels);
  EXPECT_EQ(back->vertex_colors, mesh.vertex_colors);
  EXPECT_TRUE(back->vertex_instance_ids.empty());  // ids come from labels.ply
}

TEST(MeshIo, ObjErrors) {
  TempDir dir;
  ASSERT_TRUE(WriteObj(SmallMesh(), dir.path(), "mesh").ok());
  std::filesystem::remove(dir / "mesh.refined_0.png");
  Expected<Mesh> no_texture = ReadObjMesh(dir / "mesh.obj");
  ASSERT_FALSE(no_texture.ok());
  EXPECT_THAT(no_texture.message(), HasSubstr("mesh.obj: missing texture"));
  EXPECT_THAT(no_texture.message(), HasSubstr("mesh.refined_0.png"));

  std::filesystem::remove(dir / "mesh.refined.mtl");
  Expected<Mesh> no_mtl = ReadObjMesh(dir / "mesh.obj");
  ASSERT_FALSE(no_mtl.ok());
  EXPECT_THAT(no_mtl.message(), HasSubstr("missing material library"));

  WriteText(dir / "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 7\n");
  Expected<Mesh> bad = ReadObjMesh(dir / "bad.obj");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.message(),
              HasSubstr("bad.obj: line 5: vertex index 7 out of range (3 v lines): 'f 1 2 7'"));
  EXPECT_THAT(ReadObjMesh(dir / "none.obj").message(), HasSubstr("none.obj: no such file"));
  EXPECT_THAT(ReadMesh(dir / "mesh.stl").message(), HasSubstr("unknown mesh format"));

  // Plain geometry (a quad, fan-triangulated) without materials is fine.
  WriteText(dir / "plain.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  Expected<Mesh> plain = ReadObjMesh(dir / "plain.obj");
  ASSERT_TRUE(plain.ok()) << plain.message();
  EXPECT_EQ(plain->triangles.size(), 2u);
  EXPECT_TRUE(plain->vertex_colors.empty());
}

TEST(MeshIo, TruncatedObjAndLabelsPlyAreErrors) {
  // A written mesh cut short in its face lines, and cut before its first face: both were
  // accepted by tinyobjloader alone (the second as a mesh without triangles).
  TempDir dir;
  ASSERT_TRUE(WriteObj(SmallMesh(), dir.path(), "mesh").ok());
  const std::string obj = testing::ReadTextFile(dir / "mesh.obj");
  const std::size_t last_face = obj.rfind("\nf ");
  ASSERT_NE(last_face, std::string::npos);
  WriteText(dir / "mesh.obj", obj.substr(0, last_face + 6));  // "\nf 1/1 " and a bit
  Expected<Mesh> cut_face = ReadObjMesh(dir / "mesh.obj");
  ASSERT_FALSE(cut_face.ok());
  EXPECT_THAT(cut_face.message(), HasSubstr("mesh.obj: line "));
  EXPECT_THAT(cut_face.message(), HasSubstr("(truncated file?)"));
  WriteText(dir / "mesh.obj", obj.substr(0, obj.find("\nf ") + 1));
  Expected<Mesh> no_faces = ReadObjMesh(dir / "mesh.obj");
  ASSERT_FALSE(no_faces.ok());
  EXPECT_THAT(no_faces.message(), HasSubstr("mesh.obj: 4 vertices but no faces"));

  // labels.ply cut inside its faces: the vertices (all the labels need) are complete, but the
  // file is broken and says so.
  ASSERT_TRUE(WritePly(SmallMesh(), dir / "labels.ply", true).ok());
  const std::string ply = testing::ReadTextFile(dir / "labels.ply");
  WriteText(dir / "cut.ply", ply.substr(0, ply.size() - 5));
  Expected<VertexLabels> labels = ReadPlyLabels(dir / "cut.ply");
  ASSERT_FALSE(labels.ok());
  EXPECT_THAT(labels.message(), HasSubstr("cut.ply: truncated binary body: face 1 of 2"));
  ASSERT_TRUE(WritePly(SmallMesh(), dir / "labels.ply", false).ok());
  const std::string ascii = testing::ReadTextFile(dir / "labels.ply");
  WriteText(dir / "cut.ply", ascii.substr(0, ascii.rfind("3 ")));
  Expected<VertexLabels> ascii_labels = ReadPlyLabels(dir / "cut.ply");
  ASSERT_FALSE(ascii_labels.ok());
  EXPECT_THAT(ascii_labels.message(), HasSubstr("file ends early: face 1 of 2"));
}

TEST(MeshIo, AttachLabelsByNearestVertex) {
  Mesh mesh = SmallMesh();
  mesh.vertex_instance_ids.clear();
  mesh.vertex_class_ids.clear();
  mesh.vertices.push_back({5, 5, 5});  // far from every labelled vertex
  VertexLabels labels;
  // Same surface, other order, slightly moved.
  labels.positions = {{1, 1, 1.001f}, {0, 0, 1}, {0, 1, 1.5f}, {1, 0.002f, 1}};
  labels.instance_ids = {7, 3, 9, 4};
  labels.class_ids = {70, 30, 90, 40};
  Expected<std::size_t> unmatched = AttachLabels(mesh, labels, 0.01);
  ASSERT_TRUE(unmatched.ok()) << unmatched.message();
  EXPECT_EQ(*unmatched, 1u);
  EXPECT_EQ(mesh.vertex_instance_ids, (std::vector<std::uint16_t>{3, 4, 7, 9, 0}));
  EXPECT_EQ(mesh.vertex_class_ids, (std::vector<std::uint16_t>{30, 40, 70, 90, 0}));
}

TEST(MeshIo, LargeBinaryPlyRoundTripRenders) {
  // A 320k-triangle grid: written, read back and rendered (checks the readers scale).
  Mesh mesh;
  const int n = 400;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      mesh.vertices.push_back({i * 0.01f - 2.0f, j * 0.01f - 2.0f, 3.0f});
      mesh.vertex_instance_ids.push_back(static_cast<std::uint16_t>(1 + (i >= n / 2)));
      mesh.vertex_class_ids.push_back(5);
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      mesh.triangles.emplace_back(a, a + 1, a + n + 2);
      mesh.triangles.emplace_back(a, a + n + 2, a + n + 1);
    }
  }
  TempDir dir;
  ASSERT_TRUE(WritePly(mesh, dir / "grid.ply", true).ok());
  Expected<Mesh> back = ReadPlyMesh(dir / "grid.ply");
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->triangles.size(), 320000u);
  EXPECT_EQ(back->vertex_instance_ids, mesh.vertex_instance_ids);
  auto scene = RenderScene::Create(std::move(back.value()));
  ASSERT_TRUE(scene.ok()) << scene.message();
  RenderOptions options;
  options.instances = true;
  const RenderedFrame frame = scene->Render({100, 100, 50, 50, 101, 101}, Pose{}, options);
  EXPECT_EQ(frame.depth_mm.at(50, 50), 3000);
  EXPECT_EQ(frame.instance_ids.at(10, 50), 1);
  EXPECT_EQ(frame.instance_ids.at(90, 50), 2);
}

}  // namespace
}  // namespace rio10
