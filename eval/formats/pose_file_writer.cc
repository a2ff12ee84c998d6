// FormatPoseFile and WritePoseFile of eval/formats/pose_file.h, and the convention names.
#include <algorithm>
#include <charconv>
#include <iterator>
#include <string>
#include <system_error>

#include "eval/formats/pose_file.h"
#include "metrics/base/file_io.h"

namespace rio10 {
namespace {

namespace fs = std::filesystem;

constexpr PoseConvention kConventions[] = {
    PoseConvention::kCameraToWorld, PoseConvention::kWorldToCamera, PoseConvention::kKapture};

void AppendNumber(std::string* out, double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out->append(buffer, ec == std::errc() ? end : buffer);
}

}  // namespace

std::string_view PoseConventionName(PoseConvention convention) {
  switch (convention) {
    case PoseConvention::kCameraToWorld:
      return "camera-to-world";
    case PoseConvention::kWorldToCamera:
      return "world-to-camera";
    case PoseConvention::kKapture:
      return "kapture";
  }
  return "camera-to-world";
}

std::optional<PoseConvention> ParsePoseConvention(std::string_view name) {
  for (const PoseConvention convention : kConventions) {
    if (name == PoseConventionName(convention)) return convention;
  }
  return std::nullopt;
}

std::string PoseConventionChoices() {
  std::string out;
  for (std::size_t i = 0; i < std::size(kConventions); ++i) {
    if (i > 0) out += i + 1 == std::size(kConventions) ? " or " : ", ";
    out += PoseConventionName(kConventions[i]);
  }
  return out;
}

std::string FormatPoseFile(const std::vector<PoseRecord>& records, PoseConvention convention) {
  const bool kapture = convention == PoseConvention::kKapture;
  const bool confidence = !kapture && !records.empty() &&
                          std::all_of(records.begin(), records.end(),
                                      [](const PoseRecord& r) { return r.confidence.has_value(); });
  std::string out;
  out.reserve(records.size() * 160 + 128);
  if (kapture) {
    out += "# kapture format: 1.0\n# timestamp, device_id, qw, qx, qy, qz, tx, ty, tz\n";
  } else {
    out += "# frame_id qw qx qy qz tx ty tz";
    out += confidence ? " confidence" : "";
    out += " (";
    out += PoseConventionName(convention);
    out += ")\n";
  }
  const std::string_view separator = kapture ? ", " : " ";
  for (const PoseRecord& record : records) {
    const Pose pose = convention == PoseConvention::kCameraToWorld
                          ? record.world_from_cam
                          : record.world_from_cam.Inverse();
    if (kapture) {
      out += std::to_string(record.frame.index);
      out += separator;
      out += record.frame.sequence.ToString();
    } else {
      out += record.frame.ToString();
    }
    const Eigen::Quaterniond& q = pose.rotation;
    for (const double value : {q.w(), q.x(), q.y(), q.z(), pose.translation.x(),
                               pose.translation.y(), pose.translation.z()}) {
      out += separator;
      AppendNumber(&out, value);
    }
    if (confidence) {
      out += separator;
      AppendNumber(&out, *record.confidence);
    }
    out += '\n';
  }
  return out;
}

Status WritePoseFile(const fs::path& path, const std::vector<PoseRecord>& records,
                     PoseConvention convention) {
  return WriteFileAtomically(path, FormatPoseFile(records, convention));
}

}  // namespace rio10
