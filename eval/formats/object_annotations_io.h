// Object-change annotations in the 3RScan.json format (docs/METRICS.md#object-re-localization):
//   [{"reference": scan id, "type": split,
//     "ambiguity": [[{"instance_source": 34, "instance_target": 35, "transform": [16]}, ...]],
//     "scans": [{"reference": rescan id, "transform": [16],
//                "rigid": [{"instance_reference": 35, "instance_rescan": 35, "symmetry": 0,
//                           "transform": [16]}], "removed": [ids], "nonrigid": [ids]}]}, ...]
// Transforms are 16 numbers in column-major order (translation at indices 12-14), metres. A
// rigid transform moves the instance from the reference scan into the re-scan; an ambiguity
// transform aligns instance_source onto the look-alike instance_target in the reference scan.
// Instance ids are integers (a string of digits is accepted too). Unknown keys are ignored.
// Errors name the file and the JSON path of the bad value ("3RScan.json: /0/scans/2/rigid/1/
// symmetry: expected 0, 1, 2 or 3, got 7").
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "metrics/base/expected.h"
#include "metrics/object_symmetry.h"

namespace rio10 {

struct RigidChange {
  int instance_reference = 0;  // instance id in the reference scan
  int instance_rescan = 0;     // instance id in the re-scan
  ObjectSymmetry symmetry = ObjectSymmetry::kNone;
  Eigen::Matrix4d rescan_from_reference = Eigen::Matrix4d::Identity();  // "transform"
};

struct RescanAnnotation {
  std::string id;                                 // the re-scan's "reference" field
  std::optional<Eigen::Matrix4d> scan_transform;  // the re-scan's "transform", if given
  std::vector<RigidChange> rigid;
  std::vector<int> removed;
  std::vector<int> nonrigid;
};

struct AmbiguityLink {
  int instance_source = 0;
  int instance_target = 0;
  Eigen::Matrix4d target_from_source = Eigen::Matrix4d::Identity();  // "transform"
};

struct SceneAnnotation {
  std::string reference;  // the reference scan id
  std::string type;       // split ("train", "validation", "test"); may be empty
  std::vector<std::vector<AmbiguityLink>> ambiguity;
  std::vector<RescanAnnotation> rescans;
};

struct ObjectAnnotations {
  std::vector<SceneAnnotation> scenes;  // file order; scan ids unique across the file
  // re-scan id -> its reference scan id.
  std::map<std::string, std::string> ReferenceOfRescan() const;
};

// 16 numbers in column-major order -> matrix (m(row, col) = values[col * 4 + row]).
Eigen::Matrix4d MatrixFromColumnMajor(const std::array<double, 16>& values);
std::array<double, 16> ColumnMajorValues(const Eigen::Matrix4d& matrix);

// A JSON array of 16 finite numbers, column-major, a rigid transform: last row 0 0 0 1 (to
// 1e-4) and a rotation part orthonormal to 1e-2 with determinant +1 (re-orthonormalised).
// Errors are "NAME: PATH: ..." and say when the matrix looks row-major.
Expected<Eigen::Matrix4d> ParseColumnMajorTransform(const nlohmann::json& value,
                                                    std::string_view name, const std::string& path);

Expected<ObjectAnnotations> ParseObjectAnnotations(const nlohmann::json& document,
                                                   std::string_view name);
Expected<ObjectAnnotations> ReadObjectAnnotations(const std::filesystem::path& path);

nlohmann::json ObjectAnnotationsJson(const ObjectAnnotations& annotations);
Status WriteObjectAnnotations(const std::filesystem::path& path,
                              const ObjectAnnotations& annotations);

// Every instance that looks like `instance` in the scene (through any chain of ambiguity
// links, in either direction) with the transform aligning `instance` onto it, reference-scan
// coordinates; `instance` itself is not included.
std::map<int, Eigen::Matrix4d> LookAlikesOf(const SceneAnnotation& scene, int instance);

}  // namespace rio10
