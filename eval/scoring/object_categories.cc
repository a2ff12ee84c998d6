#include "eval/scoring/object_categories.h"
#include "metrics/base/embedded_text.h"
#include "metrics/base/file_io.h"

#include <algorithm>
#include <cstddef>
#include <string>

namespace rio10::category_assets {
extern const std::string_view kCategories[];
extern const std::size_t kCategoriesChunkCount;
}  // namespace rio10::category_assets

namespace rio10 {
namespace {

std::string Normalise(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
    text.remove_suffix(1);
  }
  std::string out(text);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

}  // namespace

std::string_view DefaultObjectCategoriesText() {
  // eval/scoring/object_categories.txt, compiled in at build time.
  static const std::string text =
      JoinEmbeddedChunks(category_assets::kCategories, category_assets::kCategoriesChunkCount);
  return text;
}

const std::string& ObjectCategories::CategoryOf(std::string_view label) const {
  static const std::string kOther = std::string(kOtherCategory);
  const auto it = category_of_label.find(Normalise(label));
  return it == category_of_label.end() ? kOther : it->second;
}

Expected<ObjectCategories> ParseObjectCategories(std::string_view contents, std::string_view name) {
  ObjectCategories categories;
  std::map<std::string, int> line_of_label;
  int line_number = 0;
  std::size_t pos = 0;
  while (pos < contents.size()) {
    std::size_t end = contents.find('\n', pos);
    if (end == std::string_view::npos) end = contents.size();
    const std::string_view line = contents.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    const std::string trimmed = Normalise(line);
    if (trimmed.empty() || trimmed.front() == '#') continue;
    const std::size_t tab = line.find('\t');
    const std::string where = std::string(name) + ":" + std::to_string(line_number) + ": ";
    if (tab == std::string_view::npos) {
      return Error{where + "expected `label<TAB>category`, got \"" +
                   std::string(line.substr(0, 120)) + "\" (no tab)"};
    }
    const std::string label = Normalise(line.substr(0, tab));
    const std::string category = Normalise(line.substr(tab + 1));
    if (label.empty() || category.empty() || category.find('\t') != std::string::npos) {
      return Error{where + "expected `label<TAB>category`, got \"" +
                   std::string(line.substr(0, 120)) + "\""};
    }
    if (const auto [it, inserted] = line_of_label.emplace(label, line_number); !inserted) {
      return Error{where + "label \"" + label + "\" is already mapped on line " +
                   std::to_string(it->second)};
    }
    categories.category_of_label.emplace(label, category);
    if (std::find(categories.order.begin(), categories.order.end(), category) ==
        categories.order.end()) {
      categories.order.push_back(category);
    }
  }
  if (categories.category_of_label.empty()) {
    return Error{std::string(name) + ": no `label<TAB>category` line"};
  }
  return categories;
}

ObjectCategories DefaultObjectCategories() {
  return ParseObjectCategories(DefaultObjectCategoriesText(), "object_categories.txt (built in)")
      .value();
}

Expected<ObjectCategories> ReadObjectCategories(const std::filesystem::path& path) {
  Expected<std::string> text = ReadFile(path);
  if (!text) return text.error();
  return ParseObjectCategories(*text, path.string());
}

}  // namespace rio10
