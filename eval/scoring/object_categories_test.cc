#include "eval/scoring/object_categories.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>


#include "tests/testing/fixture_files.h"
#include "tests/testing/temp_dir.h"

namespace rio10 {
namespace {

using ::testing::HasSubstr;

TEST(ObjectCategories, BuiltInMappingEqualsTheShippedFile) {
  const auto path = testing::SourceDir() / "eval/scoring/object_categories.txt";
  EXPECT_EQ(testing::ReadTextFile(path), DefaultObjectCategoriesText());
}

TEST(ObjectCategories, DefaultHasTheSevenSpecCategoriesInOrder) {
  const ObjectCategories categories = DefaultObjectCategories();
  EXPECT_EQ(categories.order, (std::vector<std::string>{"seating", "tables", "items", "beds/sofas",
                                                        "cushions", "appliances", "structures"}));
  EXPECT_EQ(categories.CategoryOf("Chair"), "seating");
  EXPECT_EQ(categories.CategoryOf(" coffee table "), "tables");
  EXPECT_EQ(categories.CategoryOf("pillow"), "cushions");
  EXPECT_EQ(categories.CategoryOf("sofa"), "beds/sofas");
  EXPECT_EQ(categories.CategoryOf("something new"), "other");
}

TEST(ObjectCategories, ParseErrorsNameFileAndLine) {
  EXPECT_THAT(ParseObjectCategories("# c\nchair seating\n", "cats.txt").message(),
              HasSubstr("cats.txt:2: expected `label<TAB>category`"));
  EXPECT_THAT(ParseObjectCategories("chair\tseating\nCHAIR\tother\n", "cats.txt").message(),
              HasSubstr("cats.txt:2: label \"chair\" is already mapped on line 1"));
  EXPECT_THAT(ParseObjectCategories("# only comments\n", "cats.txt").message(),
              HasSubstr("no `label<TAB>category` line"));
  testing::TempDir dir;
  testing::WriteTextFile(dir / "c.txt", "vase\tdecor\nlamp\tlight\n");
  const auto custom = ReadObjectCategories(dir / "c.txt");
  ASSERT_TRUE(custom.ok());
  EXPECT_EQ(custom->CategoryOf("Vase"), "decor");
  EXPECT_EQ(custom->order, (std::vector<std::string>{"decor", "light"}));
}

}  // namespace
}  // namespace rio10
