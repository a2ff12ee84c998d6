// Object label -> category for the per-category table of `rio10 objects`
// (docs/METRICS.md#object-re-localization: seating, tables, items, beds/sofas, cushions,
// appliances, structures). The mapping is the editable text file eval/scoring/object_categories.txt
// (`label<TAB>category`, '#' comments), compiled in as the default; `--categories FILE` replaces
// it.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "metrics/base/expected.h"

namespace rio10 {

inline constexpr std::string_view kOtherCategory = "other";  // labels the mapping lacks

struct ObjectCategories {
  std::map<std::string, std::string> category_of_label;  // lower-case trimmed label -> category
  std::vector<std::string> order;                        // categories in first-appearance order
  // The category of a label (case-insensitive), kOtherCategory when unmapped.
  const std::string& CategoryOf(std::string_view label) const;
};

// Errors name the file and line: a line without a tab, an empty label or category, a label
// mapped twice.
Expected<ObjectCategories> ParseObjectCategories(std::string_view contents, std::string_view name);
Expected<ObjectCategories> ReadObjectCategories(const std::filesystem::path& path);
ObjectCategories DefaultObjectCategories();
std::string_view DefaultObjectCategoriesText();

}  // namespace rio10
