#include "engine/io/csv_table.h"

#include <gtest/gtest.h>

namespace mojo::engine {
namespace {

TEST(CsvTable, HeaderQuotesAndPadding) {
  auto t = parseCsv("file,fps,notes\r\na.bvh,60,\"x, y\"\nb.bvh,120\n\n", "m.csv");
  ASSERT_TRUE(t.ok()) << t.error().message();
  EXPECT_EQ(t->column("fps"), 1);
  EXPECT_EQ(t->column("nope"), -1);
  ASSERT_EQ(t->rows.size(), 2u);
  EXPECT_EQ(t->rows[0][2], "x, y");
  EXPECT_EQ(t->rows[1][2], "");
}

TEST(CsvTable, TooManyFieldsNamesTheLine) {
  auto t = parseCsv("a,b\n1,2\n1,2,3\n", "m.csv");
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message().find("m.csv:3:"), std::string::npos);
  EXPECT_FALSE(parseCsv("", "e.csv").ok());
}

}  // namespace
}  // namespace mojo::engine
