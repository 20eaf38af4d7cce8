// JsonReader: strict types and ranges, defaults kept for absent fields, unknown fields named,
// the first error reported; checkDuplicateKeys finds a key given twice in one object.
#include "engine/util/json_reader.h"

#include <gtest/gtest.h>

namespace mojo::engine {
namespace {

Status readAll(const std::string& text, int* n, double* x, bool* b, std::string* s,
               std::vector<int>* v) {
  const auto j = nlohmann::json::parse(text);
  JsonReader r(j, "c.json");
  r.integer("n", n, 1, 10).number("x", x, 0, 1).boolean("b", b).text("s", s, {"a", "b"});
  r.integers("v", v, 0, 5, 3);
  return r.finish();
}

TEST(JsonReader, TypesAndRangesAreStrict) {
  int n = 3;
  double x = 0.5;
  bool b = false;
  std::string s = "a";
  std::vector<int> v = {1};
  ASSERT_TRUE(
      readAll(R"({"n": 7, "x": 0.25, "b": true, "s": "b", "v": [0, 5]})", &n, &x, &b, &s, &v).ok());
  EXPECT_EQ(n, 7);
  EXPECT_EQ(x, 0.25);
  EXPECT_TRUE(b);
  EXPECT_EQ(s, "b");
  EXPECT_EQ(v, (std::vector<int>{0, 5}));
  ASSERT_TRUE(readAll("{}", &n, &x, &b, &s, &v).ok());  // absent: kept
  EXPECT_EQ(n, 7);
  const std::pair<const char*, const char*> bad[] = {
      {R"({"n": true})", "field 'n' is true, expected a whole number from 1 to 10"},
      {R"({"n": 1.5})", "field 'n' is 1.5"},
      {R"({"n": 11})", "field 'n' is 11"},
      {R"({"n": "3"})", "field 'n' is \"3\""},
      {R"({"n": 18446744073709551615})", "field 'n' is 18446744073709551615"},
      {R"({"x": 2})", "field 'x' is 2, expected a number from 0 to 1"},
      {R"({"b": 1})", "field 'b' is 1, expected true or false"},
      {R"({"s": "c"})", "expected one of 'a', 'b'"},
      {R"({"v": [1, 2, 3, 4]})", "an array of up to 3 whole numbers"},
      {R"({"v": [9]})", "field 'v' is [9]"},
      {R"({"zzz": 1})", "unknown field 'zzz' (known: b, n, s, v, x)"},
  };
  for (const auto& [text, needle] : bad) {
    const Status st = readAll(text, &n, &x, &b, &s, &v);
    ASSERT_FALSE(st.ok()) << text;
    EXPECT_NE(st.error().message().find(needle), std::string::npos)
        << text << " -> " << st.error().message();
    EXPECT_EQ(st.error().message().rfind("c.json: ", 0), 0u) << st.error().message();
  }
  int whole = 0;
  const auto j = nlohmann::json::parse(R"({"n": 4.0})");
  JsonReader r(j, "c.json");
  r.integer("n", &whole, 0, 10);
  EXPECT_TRUE(r.finish().ok());
  EXPECT_EQ(whole, 4);  // 4.0 is a whole number
}

TEST(JsonReader, FormatAndVersionChecksNeverThrow) {
  const auto j = nlohmann::json::parse(R"({"format": "mojo-x", "version": 2, "n": "2"})");
  EXPECT_TRUE(jsonStringIs(j, "format", "mojo-x"));
  EXPECT_FALSE(jsonStringIs(j, "format", "mojo-y"));
  EXPECT_FALSE(jsonStringIs(j, "version", "2"));  // a number is not the string
  EXPECT_TRUE(jsonIntegerIs(j, "version", 2));
  EXPECT_FALSE(jsonIntegerIs(j, "n", 2));  // a string is not the number
  EXPECT_FALSE(jsonIntegerIs(j, "missing", 2));
  const auto array = nlohmann::json::parse("[1, 2]");
  EXPECT_FALSE(jsonStringIs(array, "format", "mojo-x"));
  EXPECT_FALSE(jsonIntegerIs(array, "version", 1));
  EXPECT_TRUE(jsonFieldOrNull(array, "version").is_null());
  EXPECT_EQ(jsonFieldOrNull(j, "version"), 2);
}

TEST(JsonReader, DuplicateKeysAreFound) {
  EXPECT_TRUE(checkDuplicateKeys(R"({"a": 1, "b": {"a": 2}})", "x.json").ok());
  const Status st = checkDuplicateKeys(R"({"a": 1, "b": {"c": 2, "c": 3}})", "x.json");
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message().find("the key 'c' appears twice"), std::string::npos)
      << st.error().message();
  EXPECT_TRUE(checkDuplicateKeys("not json", "x.json").ok());  // the caller's parse reports it
}

}  // namespace
}  // namespace mojo::engine
