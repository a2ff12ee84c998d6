// Instance centres for the object re-localization error (docs/METRICS.md#object-re-localization):
// the point in the reference scan, metres, whose displacement is the translation error. 3RScan.json
// gives no centres, so they come either from a centres file or from the reference scan's
// labels.ply.
//   Centres file: one `scan_id instance_id cx cy cz` per line (reference-scan coordinates,
//   metres), any run of spaces/tabs, '#' comments; errors name the file, line and value.
//   labels.ply: the centre of the axis-aligned bounding box of the vertices whose objectId is
//   the instance (the box centre, not the vertex mean, so that uneven vertex density does not
//   pull it).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <utility>

#include "metrics/base/expected.h"

namespace rio10 {

// (scan id, instance id) -> centre in the scan's coordinates, metres.
using ObjectCenters = std::map<std::pair<std::string, int>, Eigen::Vector3d>;

Expected<ObjectCenters> ParseObjectCenters(std::string_view contents, std::string_view name);
Expected<ObjectCenters> ReadObjectCenters(const std::filesystem::path& path);
std::string FormatObjectCenters(const ObjectCenters& centers);
Status WriteObjectCenters(const std::filesystem::path& path, const ObjectCenters& centers);

// Bounding-box centres of every instance (objectId != 0) of one labels.ply (render/mesh_io.h).
Expected<std::map<int, Eigen::Vector3d>> CentersFromLabelsPly(const std::filesystem::path& path);

}  // namespace rio10
