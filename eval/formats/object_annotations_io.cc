#include "eval/formats/object_annotations_io.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <deque>
#include <set>

#include "eval/formats/json_file.h"
#include "metrics/base/file_io.h"

namespace rio10 {
namespace {

using nlohmann::json;

std::string Describe(const json& value) {
  std::string text = value.dump();
  if (text.size() > 60) text = text.substr(0, 60) + "...";
  return text;
}

Error PathError(std::string_view name, const std::string& path, const std::string& what) {
  return Error{std::string(name) + ": " + (path.empty() ? "/" : path) + ": " + what};
}

bool InstanceIdOf(const json& value, int* id) {
  if (value.is_number_integer() || value.is_number_unsigned()) {
    const long long number = value.get<long long>();
    if (number < 0 || number > 1000000000) return false;
    *id = static_cast<int>(number);
    return true;
  }
  if (value.is_string()) {
    const std::string text = value.get<std::string>();
    if (text.empty() || text.size() > 9) return false;
    for (const char c : text) {
      if (c < '0' || c > '9') return false;
    }
    *id = std::stoi(text);
    return true;
  }
  return false;
}

Expected<int> RequiredInstance(const json& object, const char* key, std::string_view name,
                               const std::string& path) {
  const auto it = object.find(key);
  if (it == object.end()) return PathError(name, path, std::string("missing key \"") + key + "\"");
  int id = 0;
  if (!InstanceIdOf(*it, &id)) {
    return PathError(name, path + "/" + key,
                     "expected an instance id (a non-negative integer), got " + Describe(*it));
  }
  return id;
}

Expected<std::string> RequiredString(const json& object, const char* key, std::string_view name,
                                     const std::string& path) {
  const auto it = object.find(key);
  if (it == object.end()) return PathError(name, path, std::string("missing key \"") + key + "\"");
  if (!it->is_string() || it->get<std::string>().empty()) {
    return PathError(name, path + "/" + key, "expected a non-empty string, got " + Describe(*it));
  }
  return it->get<std::string>();
}

Expected<std::vector<int>> OptionalIdList(const json& object, const char* key,
                                          std::string_view name, const std::string& path) {
  std::vector<int> ids;
  const auto it = object.find(key);
  if (it == object.end() || it->is_null()) return ids;
  if (!it->is_array()) {
    return PathError(name, path + "/" + key,
                     "expected an array of instance ids, got " + Describe(*it));
  }
  for (std::size_t i = 0; i < it->size(); ++i) {
    int id = 0;
    if (!InstanceIdOf((*it)[i], &id)) {
      return PathError(name, path + "/" + key + "/" + std::to_string(i),
                       "expected an instance id, got " + Describe((*it)[i]));
    }
    ids.push_back(id);
  }
  return ids;
}

Expected<json::const_iterator> RequiredArray(const json& object, const char* key,
                                             std::string_view name, const std::string& path) {
  const auto it = object.find(key);
  if (it == object.end()) return PathError(name, path, std::string("missing key \"") + key + "\"");
  if (!it->is_array())
    return PathError(name, path + "/" + key, "expected an array, got " + Describe(*it));
  return it;
}

Eigen::Matrix4d Inverse(const Eigen::Matrix4d& rigid) {
  Eigen::Matrix4d inverse = Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d r_t = rigid.topLeftCorner<3, 3>().transpose();
  inverse.topLeftCorner<3, 3>() = r_t;
  inverse.topRightCorner<3, 1>() = -r_t * rigid.topRightCorner<3, 1>();
  return inverse;
}

}  // namespace

std::map<std::string, std::string> ObjectAnnotations::ReferenceOfRescan() const {
  std::map<std::string, std::string> reference_of;
  for (const SceneAnnotation& scene : scenes) {
    for (const RescanAnnotation& rescan : scene.rescans) reference_of[rescan.id] = scene.reference;
  }
  return reference_of;
}

Eigen::Matrix4d MatrixFromColumnMajor(const std::array<double, 16>& values) {
  Eigen::Matrix4d m;
  for (int col = 0; col < 4; ++col) {
    for (int row = 0; row < 4; ++row) m(row, col) = values[col * 4 + row];
  }
  return m;
}

std::array<double, 16> ColumnMajorValues(const Eigen::Matrix4d& matrix) {
  std::array<double, 16> values{};
  for (int col = 0; col < 4; ++col) {
    for (int row = 0; row < 4; ++row) values[col * 4 + row] = matrix(row, col);
  }
  return values;
}

Expected<Eigen::Matrix4d> ParseColumnMajorTransform(const json& value, std::string_view name,
                                                    const std::string& path) {
  if (!value.is_array() || value.size() != 16) {
    return PathError(name, path,
                     "expected 16 numbers (a 4x4 matrix, column-major), got " + Describe(value));
  }
  std::array<double, 16> values{};
  for (int i = 0; i < 16; ++i) {
    if (!value[i].is_number() || !std::isfinite(value[i].get<double>())) {
      return PathError(name, path + "/" + std::to_string(i),
                       "expected a finite number, got " + Describe(value[i]));
    }
    values[i] = value[i].get<double>();
  }
  const Eigen::Matrix4d m = MatrixFromColumnMajor(values);
  const bool last_row_ok = std::abs(m(3, 0)) < 1e-4 && std::abs(m(3, 1)) < 1e-4 &&
                           std::abs(m(3, 2)) < 1e-4 && std::abs(m(3, 3) - 1) < 1e-4;
  if (!last_row_ok) {
    const bool looks_row_major = std::abs(values[12]) < 1e-9 && std::abs(values[13]) < 1e-9 &&
                                 std::abs(values[14]) < 1e-9 && std::abs(values[15] - 1) < 1e-4;
    return PathError(name, path,
                     "the last matrix row (values 3, 7, 11, 15) must be 0 0 0 1, got " +
                         Describe(json::array({values[3], values[7], values[11], values[15]})) +
                         (looks_row_major ? " (the numbers look row-major: the format is "
                                            "column-major, translation at indices 12-14)"
                                          : ""));
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double deviation = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (deviation > 1e-2 || r.determinant() <= 0) {
    return PathError(
        name, path,
        "the rotation part is not a rotation (|R^T R - I| = " + std::to_string(deviation) +
            ", det = " + std::to_string(r.determinant()) + ")");
  }
  // Nearest rotation (SVD), so the angles computed later are exact for this rotation.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix4d rigid = m;
  rigid.topLeftCorner<3, 3>() = svd.matrixU() * svd.matrixV().transpose();
  rigid.row(3) << 0, 0, 0, 1;
  return rigid;
}

namespace {

// Every scan id (reference or re-scan) once in the whole file.
class ScanIds {
 public:
  explicit ScanIds(std::string_view name) : name_(name) {}
  Status Claim(const std::string& id, const std::string& path) {
    const auto [it, inserted] = paths_.emplace(id, path);
    if (!inserted) {
      return PathError(name_, path,
                       "scan \"" + id + "\" appears twice (first at " + it->second + ")");
    }
    return OkStatus();
  }

 private:
  std::string_view name_;
  std::map<std::string, std::string> paths_;
};

Expected<AmbiguityLink> ParseAmbiguityLink(const json& link, std::string_view name,
                                           const std::string& link_path) {
  if (!link.is_object())
    return PathError(name, link_path, "expected an object, got " + Describe(link));
  AmbiguityLink out;
  auto source = RequiredInstance(link, "instance_source", name, link_path);
  if (!source.ok()) return source.error();
  auto target = RequiredInstance(link, "instance_target", name, link_path);
  if (!target.ok()) return target.error();
  const auto transform = link.find("transform");
  if (transform == link.end()) return PathError(name, link_path, "missing key \"transform\"");
  auto matrix = ParseColumnMajorTransform(*transform, name, link_path + "/transform");
  if (!matrix.ok()) return matrix.error();
  out.instance_source = *source;
  out.instance_target = *target;
  out.target_from_source = *matrix;
  return out;
}

Status ParseAmbiguity(const json& entry, std::string_view name, const std::string& path,
                      SceneAnnotation& scene) {
  const auto ambiguity = entry.find("ambiguity");
  if (ambiguity == entry.end() || ambiguity->is_null()) return OkStatus();
  if (!ambiguity->is_array()) {
    return PathError(name, path + "/ambiguity",
                     "expected an array of groups, got " + Describe(*ambiguity));
  }
  for (std::size_t g = 0; g < ambiguity->size(); ++g) {
    const json& group = (*ambiguity)[g];
    const std::string group_path = path + "/ambiguity/" + std::to_string(g);
    // A group may also be a single link object (seen in hand-made files).
    const json links = group.is_object() ? json::array({group}) : group;
    if (!links.is_array())
      return PathError(name, group_path, "expected an array of links, got " + Describe(group));
    std::vector<AmbiguityLink> parsed;
    for (std::size_t l = 0; l < links.size(); ++l) {
      const std::string link_path =
          group.is_object() ? group_path : group_path + "/" + std::to_string(l);
      auto link = ParseAmbiguityLink(links[l], name, link_path);
      if (!link.ok()) return link.error();
      parsed.push_back(*link);
    }
    scene.ambiguity.push_back(std::move(parsed));
  }
  return OkStatus();
}

Expected<RigidChange> ParseRigidChange(const json& change, std::string_view name,
                                       const std::string& change_path) {
  if (!change.is_object())
    return PathError(name, change_path, "expected an object, got " + Describe(change));
  RigidChange out;
  auto ref_instance = RequiredInstance(change, "instance_reference", name, change_path);
  if (!ref_instance.ok()) return ref_instance.error();
  out.instance_reference = *ref_instance;
  out.instance_rescan = out.instance_reference;
  if (change.contains("instance_rescan")) {
    auto rescan_instance = RequiredInstance(change, "instance_rescan", name, change_path);
    if (!rescan_instance.ok()) return rescan_instance.error();
    out.instance_rescan = *rescan_instance;
  }
  if (const auto symmetry = change.find("symmetry"); symmetry != change.end()) {
    const auto code =
        symmetry->is_number_integer() ? ObjectSymmetryFromCode(symmetry->get<int>()) : std::nullopt;
    if (!code) {
      return PathError(name, change_path + "/symmetry",
                       "expected 0 (none), 1 (two-fold), 2 (four-fold) or 3 "
                       "(rotational), got " +
                           Describe(*symmetry));
    }
    out.symmetry = *code;
  }
  const auto transform = change.find("transform");
  if (transform == change.end()) return PathError(name, change_path, "missing key \"transform\"");
  auto matrix = ParseColumnMajorTransform(*transform, name, change_path + "/transform");
  if (!matrix.ok()) return matrix.error();
  out.rescan_from_reference = *matrix;
  return out;
}

Status ParseRigidChanges(const json& scan, std::string_view name, const std::string& scan_path,
                         RescanAnnotation& rescan) {
  const auto rigid = scan.find("rigid");
  if (rigid == scan.end() || rigid->is_null()) return OkStatus();
  if (!rigid->is_array())
    return PathError(name, scan_path + "/rigid", "expected an array, got " + Describe(*rigid));
  std::set<int> seen;
  for (std::size_t c = 0; c < rigid->size(); ++c) {
    const std::string change_path = scan_path + "/rigid/" + std::to_string(c);
    auto change = ParseRigidChange((*rigid)[c], name, change_path);
    if (!change.ok()) return change.error();
    if (!seen.insert(change->instance_reference).second) {
      return PathError(name, change_path + "/instance_reference",
                       "instance " + std::to_string(change->instance_reference) +
                           " has two rigid changes in re-scan \"" + rescan.id + "\"");
    }
    rescan.rigid.push_back(*change);
  }
  return OkStatus();
}

Expected<RescanAnnotation> ParseRescan(const json& scan, std::string_view name,
                                       const std::string& scan_path, ScanIds& ids) {
  if (!scan.is_object())
    return PathError(name, scan_path, "expected an object, got " + Describe(scan));
  RescanAnnotation rescan;
  auto id = RequiredString(scan, "reference", name, scan_path);
  if (!id.ok()) return id.error();
  rescan.id = *id;
  if (Status st = ids.Claim(rescan.id, scan_path + "/reference"); !st.ok()) return st.error();
  if (const auto transform = scan.find("transform");
      transform != scan.end() && !transform->is_null()) {
    auto matrix = ParseColumnMajorTransform(*transform, name, scan_path + "/transform");
    if (!matrix.ok()) return matrix.error();
    rescan.scan_transform = *matrix;
  }
  auto removed = OptionalIdList(scan, "removed", name, scan_path);
  if (!removed.ok()) return removed.error();
  rescan.removed = *removed;
  auto nonrigid = OptionalIdList(scan, "nonrigid", name, scan_path);
  if (!nonrigid.ok()) return nonrigid.error();
  rescan.nonrigid = *nonrigid;
  if (Status st = ParseRigidChanges(scan, name, scan_path, rescan); !st.ok()) return st.error();
  return rescan;
}

Expected<SceneAnnotation> ParseScene(const json& entry, std::string_view name,
                                     const std::string& path, ScanIds& ids) {
  if (!entry.is_object())
    return PathError(name, path, "expected an object, got " + Describe(entry));
  SceneAnnotation scene;
  auto reference = RequiredString(entry, "reference", name, path);
  if (!reference.ok()) return reference.error();
  scene.reference = *reference;
  if (Status st = ids.Claim(scene.reference, path + "/reference"); !st.ok()) return st.error();
  if (const auto type = entry.find("type"); type != entry.end() && type->is_string()) {
    scene.type = type->get<std::string>();
  }
  if (Status st = ParseAmbiguity(entry, name, path, scene); !st.ok()) return st.error();
  auto scans = RequiredArray(entry, "scans", name, path);
  if (!scans.ok()) return scans.error();
  for (std::size_t r = 0; r < (*scans)->size(); ++r) {
    auto rescan = ParseRescan((**scans)[r], name, path + "/scans/" + std::to_string(r), ids);
    if (!rescan.ok()) return rescan.error();
    scene.rescans.push_back(std::move(*rescan));
  }
  return scene;
}

}  // namespace

Expected<ObjectAnnotations> ParseObjectAnnotations(const json& document, std::string_view name) {
  if (!document.is_array()) {
    return PathError(name, "", "expected an array of scenes, got " + Describe(document));
  }
  ObjectAnnotations annotations;
  ScanIds ids(name);
  for (std::size_t s = 0; s < document.size(); ++s) {
    auto scene = ParseScene(document[s], name, "/" + std::to_string(s), ids);
    if (!scene.ok()) return scene.error();
    annotations.scenes.push_back(std::move(*scene));
  }
  return annotations;
}

Expected<ObjectAnnotations> ReadObjectAnnotations(const std::filesystem::path& path) {
  const auto document = ReadJsonFile(path);
  if (!document.ok()) return document.error();
  return ParseObjectAnnotations(*document, path.string());
}

json ObjectAnnotationsJson(const ObjectAnnotations& annotations) {
  json scenes = json::array();
  for (const SceneAnnotation& scene : annotations.scenes) {
    json ambiguity = json::array();
    for (const auto& group : scene.ambiguity) {
      json links = json::array();
      for (const AmbiguityLink& link : group) {
        links.push_back({{"instance_source", link.instance_source},
                         {"instance_target", link.instance_target},
                         {"transform", ColumnMajorValues(link.target_from_source)}});
      }
      ambiguity.push_back(std::move(links));
    }
    json scans = json::array();
    for (const RescanAnnotation& rescan : scene.rescans) {
      json rigid = json::array();
      for (const RigidChange& change : rescan.rigid) {
        rigid.push_back({{"instance_reference", change.instance_reference},
                         {"instance_rescan", change.instance_rescan},
                         {"symmetry", ObjectSymmetryCode(change.symmetry)},
                         {"transform", ColumnMajorValues(change.rescan_from_reference)}});
      }
      json out = {{"reference", rescan.id},
                  {"rigid", std::move(rigid)},
                  {"removed", rescan.removed},
                  {"nonrigid", rescan.nonrigid}};
      if (rescan.scan_transform) out["transform"] = ColumnMajorValues(*rescan.scan_transform);
      scans.push_back(std::move(out));
    }
    scenes.push_back({{"reference", scene.reference},
                      {"type", scene.type},
                      {"ambiguity", std::move(ambiguity)},
                      {"scans", std::move(scans)}});
  }
  return scenes;
}

Status WriteObjectAnnotations(const std::filesystem::path& path,
                              const ObjectAnnotations& annotations) {
  return WriteFileAtomically(path, ObjectAnnotationsJson(annotations).dump(1) + "\n");
}

std::map<int, Eigen::Matrix4d> LookAlikesOf(const SceneAnnotation& scene, int instance) {
  // Breadth-first over the links (both directions), composing the alignments on the way.
  std::map<int, Eigen::Matrix4d> aligned = {{instance, Eigen::Matrix4d::Identity()}};
  std::deque<int> queue = {instance};
  while (!queue.empty()) {
    const int current = queue.front();
    queue.pop_front();
    const Eigen::Matrix4d current_from_instance = aligned.at(current);
    for (const auto& group : scene.ambiguity) {
      for (const AmbiguityLink& link : group) {
        int next = -1;
        Eigen::Matrix4d next_from_current;
        if (link.instance_source == current) {
          next = link.instance_target;
          next_from_current = link.target_from_source;
        } else if (link.instance_target == current) {
          next = link.instance_source;
          next_from_current = Inverse(link.target_from_source);
        }
        if (next < 0 || aligned.contains(next)) continue;
        aligned.emplace(next, next_from_current * current_from_instance);
        queue.push_back(next);
      }
    }
  }
  aligned.erase(instance);
  return aligned;
}

}  // namespace rio10
