#include "engine/io/text_parser.h"

#include <gtest/gtest.h>

namespace mojo::engine {
namespace {

TEST(LineReader, HandlesLfCrlfAndCr) {
  LineReader r("a\r\nb\nc\rd");
  std::string_view line;
  std::vector<std::string> lines;
  while (r.next(&line)) lines.emplace_back(line);
  EXPECT_EQ(lines, (std::vector<std::string>{"a", "b", "c", "d"}));
  EXPECT_EQ(r.lineNumber(), 4);
}

TEST(LineReader, EmptyLinesCount) {
  LineReader r("\n\nx\n");
  std::string_view line;
  int n = 0;
  while (r.next(&line)) ++n;
  EXPECT_EQ(n, 3);
}

TEST(TokenStream, TokensCarryLineNumbers) {
  LineReader r("ROOT Hips\n\t{  OFFSET 1 2 3\n}");
  TokenStream t(&r);
  std::string_view tok;
  ASSERT_TRUE(t.next(&tok));
  EXPECT_EQ(tok, "ROOT");
  ASSERT_TRUE(t.next(&tok));
  ASSERT_TRUE(t.next(&tok));
  EXPECT_EQ(tok, "{");
  EXPECT_EQ(t.lineNumber(), 2);
}

TEST(ParseDouble, StrictAndFinite) {
  double v = 0;
  EXPECT_TRUE(parseDouble("1.5", &v));
  EXPECT_EQ(v, 1.5);
  EXPECT_TRUE(parseDouble("-.0083333", &v));
  EXPECT_TRUE(parseDouble("+2e3", &v));
  EXPECT_EQ(v, 2000);
  EXPECT_TRUE(parseDouble("7.62852e-016", &v));
  EXPECT_FALSE(parseDouble("nan", &v));
  EXPECT_FALSE(parseDouble("inf", &v));
  EXPECT_FALSE(parseDouble("1e999", &v));
  EXPECT_FALSE(parseDouble("1.5x", &v));
  EXPECT_FALSE(parseDouble("", &v));
  EXPECT_FALSE(parseDouble("+", &v));
}

TEST(ParseLong, Strict) {
  long v = 0;
  EXPECT_TRUE(parseLong("42", &v));
  EXPECT_EQ(v, 42);
  EXPECT_FALSE(parseLong("4.2", &v));
  EXPECT_FALSE(parseLong("99999999999999999999999", &v));
}

TEST(SplitCsvLine, QuotedFields) {
  auto f = splitCsvLine(R"(1,"a, ""b""",,x)");
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[1], "a, \"b\"");
  EXPECT_EQ(f[2], "");
}

}  // namespace
}  // namespace mojo::engine
