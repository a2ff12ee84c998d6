#include "eval/scoring/object_categories.h"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace rio10 {
namespace {

// The shipped eval/scoring/object_categories.txt, compiled in (object_categories_test.cc
// checks that the two stay equal; folder CMake only globs *.cc, so no generated source).
constexpr std::string_view kDefaultCategories =
    R"RIO10(# Object label -> category for `rio10 objects` (SPEC section 8, thesis Tbl. 9.3).
# One `label<TAB>category` per line; labels are compared case-insensitively after trimming.
# Edit freely, or pass your own file with `rio10 objects --categories FILE`. Labels not
# listed fall into the category "other". Categories are reported in the order they first
# appear here. This file is also compiled into rio10 (eval/scoring/object_categories.cc) as the
# default; eval/scoring/object_categories_test.cc checks that the two agree.
chair	seating
armchair	seating
office chair	seating
stool	seating
bench	seating
footstool	seating
rocking chair	seating
chairs	seating
bar stool	seating
high chair	seating
folding chair	seating
kids chair	seating
ottoman	seating
pouf	seating
beanbag	seating
bean bag	seating
baby seat	seating
seat	seating
table	tables
coffee table	tables
side table	tables
dining table	tables
desk	tables
nightstand	tables
bedside table	tables
round table	tables
kitchen table	tables
tv stand	tables
stand	tables
counter	tables
kitchen counter	tables
computer desk	tables
dressing table	tables
tables	tables
folding table	tables
box	items
bag	items
basket	items
plant	items
flowers	items
lamp	items
ceiling lamp	items
standing lamp	items
table lamp	items
book	items
books	items
bottle	items
vase	items
pot	items
bucket	items
toy	items
backpack	items
shoes	items
shoe	items
clothes	items
towel	items
picture	items
frame	items
trash can	items
bin	items
garbage bin	items
laundry basket	items
suitcase	items
decoration	items
cup	items
bowl	items
clock	items
candle	items
cardboard	items
boxes	items
ball	items
blanket	items
jacket	items
paper	items
papers	items
magazine	items
mirror	items
object	items
shelf object	items
rack	items
container	items
can	items
jar	items
umbrella	items
hanger	items
clothes dryer	items
stuffed animal	items
teddy bear	items
guitar	items
tray	items
plate	items
board	items
whiteboard	items
poster	items
bed	beds/sofas
sofa	beds/sofas
couch	beds/sofas
sofa bed	beds/sofas
bunk bed	beds/sofas
futon	beds/sofas
double bed	beds/sofas
single bed	beds/sofas
sofa chair	beds/sofas
l-shaped sofa	beds/sofas
corner sofa	beds/sofas
baby bed	beds/sofas
crib	beds/sofas
mattress	beds/sofas
pillow	cushions
cushion	cushions
sofa cushion	cushions
seat cushion	cushions
pillows	cushions
cushions	cushions
floor mat	cushions
mat	cushions
rug	cushions
carpet	cushions
bath mat	cushions
tv	appliances
monitor	appliances
computer	appliances
laptop	appliances
refrigerator	appliances
fridge	appliances
microwave	appliances
oven	appliances
stove	appliances
washing machine	appliances
dishwasher	appliances
fan	appliances
heater	appliances
radiator	appliances
printer	appliances
speaker	appliances
kettle	appliances
coffee machine	appliances
coffee maker	appliances
toaster	appliances
vacuum cleaner	appliances
air conditioner	appliances
range hood	appliances
extractor fan	appliances
telephone	appliances
keyboard	appliances
screen	appliances
projector	appliances
humidifier	appliances
light	appliances
wall	structures
floor	structures
ceiling	structures
door	structures
doorframe	structures
window	structures
windowsill	structures
window frame	structures
cabinet	structures
kitchen cabinet	structures
shelf	structures
bookshelf	structures
wardrobe	structures
closet	structures
curtain	structures
curtains	structures
blinds	structures
stairs	structures
sink	structures
toilet	structures
bathtub	structures
shower	structures
shower curtain	structures
column	structures
pillar	structures
beam	structures
commode	structures
drawer	structures
drawers	structures
dresser	structures
chest of drawers	structures
cupboard	structures
locker	structures
partition	structures
railing	structures
fireplace	structures
counter top	structures
kitchen hood	structures
socket	structures
switch	structures
pipe	structures
stair	structures
bar	structures
niche	structures
shelves	structures
wall frame	structures
door frame	structures
)RIO10";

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

std::string_view DefaultObjectCategoriesText() { return kDefaultCategories; }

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
  return ParseObjectCategories(kDefaultCategories, "object_categories.txt (built in)").value();
}

Expected<ObjectCategories> ReadObjectCategories(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string() + ": cannot open the file"};
  std::stringstream buffer;
  buffer << in.rdbuf();
  return ParseObjectCategories(buffer.str(), path.string());
}

}  // namespace rio10
