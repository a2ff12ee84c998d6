#include "eval/cli_grammar/cli_grammar.h"

#include <algorithm>

#include "eval/formats/pose_file.h"
#include "metrics/base/file_io.h"

namespace rio10::cli {
namespace {

std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

std::optional<int> Parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  return std::nullopt;
}

CLI::Option* AddQuiet(CLI::App& app, bool& quiet) {
  quiet = false;
  return app.add_flag("--quiet", quiet,
                      "no progress line, notes or summary: only errors (and what --json asks for)");
}

CLI::Option* AddJson(CLI::App& app, bool& json, const std::string& what) {
  json = false;
  return app.add_flag("--json", json, "print " + what + " as JSON on stdout instead of text");
}

CLI::Option* AddSplit(CLI::App& app, std::string& split, const std::vector<std::string>& allowed,
                      const std::string& what) {
  split = "val";
  return app.add_option("--split", split, what)
      ->check(CLI::IsMember(allowed))
      ->capture_default_str();
}

CLI::Option* AddConvention(CLI::App& app, std::string& convention) {
  convention = std::string(PoseConventionName(PoseConvention::kCameraToWorld));
  return app
      .add_option("--convention", convention,
                  "how PRED's poses are written: camera-to-world (RIO10), world-to-camera (same 8 "
                  "columns, inverted on reading) or kapture (trajectories.txt `timestamp, "
                  "device_id, qw, qx, qy, qz, tx, ty, tz`, world-to-camera; device_id = sequence "
                  "id such as seq02_03, timestamp = frame index)")
      ->check(CLI::IsMember({std::string(PoseConventionName(PoseConvention::kCameraToWorld)),
                             std::string(PoseConventionName(PoseConvention::kWorldToCamera)),
                             std::string(PoseConventionName(PoseConvention::kKapture))}))
      ->capture_default_str();
}

CLI::Option* AddJobs(CLI::App& app, int& jobs) {
  return app.add_option("--jobs", jobs, "threads (0 = all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
}

CLI::Option* AddPoseFile(CLI::App& app, std::string& path, const std::string& what) {
  return app.add_option("PRED", path, what)->required();
}

int PrintResultFile(std::string_view verb, const std::filesystem::path& path) {
  const Expected<std::string> text = ReadFile(path);
  if (!text) {
    std::fprintf(stderr, "rio10 %.*s: %s\n", static_cast<int>(verb.size()), verb.data(),
                 text.message().c_str());
    return kExitFailed;
  }
  std::fputs(text->c_str(), stdout);
  if (!text->empty() && text->back() != '\n') std::fputs("\n", stdout);
  return kExitOk;
}

int DatasetOpenExitCode(const std::filesystem::path& root) {
  std::error_code ec;
  return std::filesystem::is_directory(root, ec) ? kExitFailed : kExitUsage;
}

std::string ClosestName(std::string_view typed, const std::vector<std::string_view>& names) {
  std::string best;
  std::size_t best_distance = typed.size() / 3 + 1;
  for (const std::string_view name : names) {
    if (typed.size() >= 2 && name.substr(0, typed.size()) == typed) return std::string(name);
    const std::size_t distance = EditDistance(typed, name);
    if (distance < best_distance) {
      best_distance = distance;
      best = std::string(name);
    }
  }
  return best;
}

}  // namespace rio10::cli
