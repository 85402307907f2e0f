#include "core/csv.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace janus {
namespace {

using Fields = std::vector<std::string>;

TEST(SplitFields, KeepsEveryFieldIncludingEmptyOnes) {
  EXPECT_EQ(SplitFields("a,b,c"), (Fields{"a", "b", "c"}));
  EXPECT_EQ(SplitFields("a,,b,"), (Fields{"a", "", "b", ""}));
  EXPECT_EQ(SplitFields(",a"), (Fields{"", "a"}));
  EXPECT_EQ(SplitFields(""), (Fields{""}));
  EXPECT_EQ(SplitFields(","), (Fields{"", ""}));
}

TEST(SplitFields, OtherSeparatorsAndNoQuoting) {
  EXPECT_EQ(SplitFields("1;2;;3", ';'), (Fields{"1", "2", "", "3"}));
  EXPECT_EQ(SplitFields("a,b", ';'), (Fields{"a,b"}));
  EXPECT_EQ(SplitFields("\"a,b\",c"), (Fields{"\"a", "b\"", "c"}));
  EXPECT_EQ(SplitFields(" a , b "), (Fields{" a ", " b "}));  // No trimming.
}

TEST(CsvReader, SkipsEmptyLinesAndCountsThem) {
  CsvReader csv("h1,h2\r\n\n1,2\r\n\r\n3,\n");
  ASSERT_TRUE(csv.Next());
  EXPECT_EQ(csv.line_number(), 1);
  EXPECT_EQ(csv.line(), "h1,h2");
  EXPECT_EQ(csv.fields(), (Fields{"h1", "h2"}));
  ASSERT_TRUE(csv.Next());
  EXPECT_EQ(csv.line_number(), 3);
  EXPECT_EQ(csv.fields(), (Fields{"1", "2"}));
  ASSERT_TRUE(csv.Next());
  EXPECT_EQ(csv.line_number(), 5);
  EXPECT_EQ(csv.fields(), (Fields{"3", ""}));
  EXPECT_FALSE(csv.Next());
  EXPECT_FALSE(csv.Next());
}

TEST(CsvReader, LastLineWithoutNewlineAndEmptyText) {
  CsvReader csv("a;b\nc", ';');
  ASSERT_TRUE(csv.Next());
  EXPECT_EQ(csv.fields(), (Fields{"a", "b"}));
  ASSERT_TRUE(csv.Next());
  EXPECT_EQ(csv.line_number(), 2);
  EXPECT_EQ(csv.fields(), (Fields{"c"}));
  EXPECT_FALSE(csv.Next());

  CsvReader empty("");
  EXPECT_FALSE(empty.Next());
  CsvReader blank("\n\r\n\n");
  EXPECT_FALSE(blank.Next());
}

TEST(CsvReader, WhitespaceOnlyLineIsAField) {
  CsvReader csv("  \n");
  ASSERT_TRUE(csv.Next());
  EXPECT_EQ(csv.fields(), (Fields{"  "}));
}

}  // namespace
}  // namespace janus
