#include "eval/scoring/object_aligned_summary.h"

#include <algorithm>
#include <cstdio>
#include <vector>

namespace rio10 {
using nlohmann::json;

namespace {

json Get(const json& object, const char* key) {
  return object.is_object() && object.contains(key) ? object.at(key) : json(nullptr);
}

std::string Percent(double share) {
  char text[32];
  std::snprintf(text, sizeof text, "%g%%", 100.0 * share);
  return text;
}

std::string Fixed(double value, int decimals) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

json Fraction(std::size_t count, std::size_t frames) {
  return frames > 0 ? json(static_cast<double>(count) / static_cast<double>(frames))
                    : json(nullptr);
}

std::string Definition(const ObjectAlignedOptions& options) {
  return "frames whose prediction fails globally (DCRE >= " + Fixed(options.dcre_threshold, 2) +
         ") but has DCRE < " + Fixed(options.dcre_threshold, 2) +
         " over the pixels of a moved object covering at least " +
         Percent(options.min_object_share) +
         " of the valid depth pixels, against the ground truth with that object's motion undone";
}

}  // namespace

void AddObjectAlignedSummary(const ObjectAlignedResult& result, const ObjectAlignedOptions& options,
                             const std::optional<PublicRelease>& release, json& summary,
                             std::string& text) {
  const bool available = !result.not_available;
  json out = {{"definition", Definition(options)},
              {"min_object_share", options.min_object_share},
              {"dcre_threshold", options.dcre_threshold},
              {"frames", result.frames},
              {"count", available ? json(result.count) : json(nullptr)},
              {"fraction", available ? Fraction(result.count, result.frames) : json(nullptr)},
              {"not_available", available ? json(nullptr) : json(*result.not_available)}};
  std::vector<std::size_t> sizes;
  for (const ObjectAlignedScene& s : result.per_scene) sizes.push_back(s.frames);
  const std::size_t min_frames = release ? release->min_frames : 0;
  const std::vector<Withholding> withheld = WithheldGroups(sizes, result.frames, min_frames);
  json scenes = json::array();
  for (std::size_t k = 0; k < result.per_scene.size(); ++k) {
    const ObjectAlignedScene& s = result.per_scene[k];
    char name[16];
    std::snprintf(name, sizeof name, "seq%02d", s.scene);
    const bool scene_available = !s.not_available;
    json row = {{"scene", name},
                {"frames", s.frames},
                {"count", scene_available ? json(s.count) : json(nullptr)},
                {"fraction", scene_available ? Fraction(s.count, s.frames) : json(nullptr)},
                {"not_available", scene_available ? json(nullptr) : json(*s.not_available)}};
    if (withheld[k] != Withholding::kPublished) {
      row["count"] = nullptr;
      row["fraction"] = nullptr;
      row["withheld"] = WithheldReason(withheld[k], min_frames);
    }
    scenes.push_back(std::move(row));
  }
  out["per_scene"] = std::move(scenes);
  json detected = json::array();
  if (!release) {
    out["candidates"] = result.candidates;
    out["instance_images"] = {{"read", result.images_read},
                              {"rendered", result.images_rendered},
                              {"ruled_out", result.images_ruled_out}};
    for (const ObjectAlignedFrame& f : result.detected) {
      detected.push_back({{"frame", f.frame.ToString()},
                          {"instance", f.instance},
                          {"object_share", f.object_share},
                          {"dcre", f.dcre},
                          {"object_dcre", f.object_dcre}});
    }
  }
  out["detected"] = std::move(detected);
  summary["metrics"][kObjectAlignedMetricKey] = out["fraction"];
  summary["object_aligned"] = std::move(out);

  text += "\nObject-aligned failures (thesis Tbl. 8.2, docs/METRICS.md): ";
  if (!available) {
    text += "not available (" + *result.not_available + ")\n";
    return;
  }
  text += Fixed(static_cast<double>(result.count) /
                    static_cast<double>(std::max<std::size_t>(result.frames, 1)),
                4) +
          " (" + std::to_string(result.count) + " of " + std::to_string(result.frames) +
          " frames): " + Definition(options) + "\n";
}

json ObjectAlignedReportSections(const json& summary) {
  const json block = Get(summary, "object_aligned");
  json sections = json::array();
  if (!block.is_object()) return sections;
  auto cell = [](const json& row, const char* key) {
    if (Get(row, "withheld").is_string()) return json("withheld");
    const json value = Get(row, key);
    return value.is_null() ? json("N/A") : value;
  };
  json rows = json::array();
  rows.push_back(
      json::array({"all", Get(block, "frames"), cell(block, "count"), cell(block, "fraction")}));
  if (const json scenes = Get(block, "per_scene"); scenes.is_array()) {
    for (const json& s : scenes) {
      rows.push_back(
          json::array({Get(s, "scene"), Get(s, "frames"), cell(s, "count"), cell(s, "fraction")}));
    }
  }
  std::string text =
      "The fraction of all ground-truth frames that were localized with respect to "
      "a moved object rather than the scene (thesis Fig. 8.6): " +
      (Get(block, "definition").is_string() ? block.at("definition").get<std::string>()
                                            : std::string("see docs/METRICS.md")) +
      " (docs/METRICS.md, \"Object-aligned failures\").";
  if (const json why = Get(block, "not_available"); why.is_string()) {
    text += " Not available: " + why.get<std::string>() + ".";
  }
  sections.push_back(
      {{"title", "Object-aligned failures (thesis Tbl. 8.2)"},
       {"text", text},
       {"table",
        {{"columns", json::array({"scene", "frames", "object-aligned frames", "fraction"})},
         {"decimals", json::array({nullptr, 0, 0, 4})},
         {"rows", rows}}}});
  const json detected = Get(block, "detected");
  if (detected.is_array() && !detected.empty()) {
    json frames = json::array();
    for (const json& f : detected) {
      frames.push_back(json::array({Get(f, "frame"), Get(f, "instance"), Get(f, "object_share"),
                                    Get(f, "dcre"), Get(f, "object_dcre")}));
    }
    sections.push_back(
        {{"title", "Object-aligned frames"},
         {"text",
          "Each frame that counts, with the moved instance (re-scan id) it fits, that object's "
          "share of the valid depth pixels, the DCRE against the ground truth and the DCRE over "
          "the object against the ground truth with the object's motion undone."},
         {"table",
          {{"columns", json::array({"frame", "instance", "object share", "DCRE", "object DCRE"})},
           {"decimals", json::array({nullptr, 0, 3, 4, 4})},
           {"rows", frames}}}});
  }
  return sections;
}

}  // namespace rio10
