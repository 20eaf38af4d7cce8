// Reading a JSON config object field by field with the type and range of each checked: a number
// where a number is expected (a boolean is not 1, 1.9 is not a whole number), whole numbers in
// their range (no wrap of -1 into an unsigned seed), strings from their choices, arrays of their
// element kind. Errors name the origin (file and place), the field, the value found and what was
// expected; fields the reader was not asked for are reported as unknown. Absent fields keep the
// value already in *out (the default). The first error wins; later calls do nothing.
//
//   JsonReader r(j, "config.json");
//   r.integer("epochs", &c.epochs, 1, 100000).number("lr", &c.lr, 0, 1).text("kind", &c.kind,
//   {"cvae", "dlow"});
//   MOJO_RETURN_IF_ERROR(r.finish());
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

class JsonReader {
 public:
  // `object` must outlive the reader. A non-object is an error at finish().
  JsonReader(const nlohmann::json& object, std::string origin);

  JsonReader& integer(const std::string& key, int* out, long long lo, long long hi);
  JsonReader& integer(const std::string& key, long* out, long long lo, long long hi);
  JsonReader& integer(const std::string& key, unsigned long* out, long long lo, long long hi);
  JsonReader& number(const std::string& key, double* out, double lo, double hi);
  JsonReader& number(const std::string& key, float* out, double lo, double hi);
  JsonReader& boolean(const std::string& key, bool* out);
  // `choices` empty: any string.
  JsonReader& text(const std::string& key, std::string* out,
                   const std::vector<std::string>& choices = {});
  JsonReader& integers(const std::string& key, std::vector<int>* out, long long lo, long long hi,
                       std::size_t max_size = 64);
  // Of a JSON type only (its elements or fields checked elsewhere, e.g. by a reader of their own).
  JsonReader& array(const std::string& key);
  JsonReader& object(const std::string& key);
  // Accepted as it is (checked elsewhere, e.g. a nested object with a reader of its own).
  JsonReader& any(const std::string& key);
  // Fails on `key`'s value, found wrong by a check of the caller's: "origin: field 'key' is
  // VALUE, expected EXPECTED" (nothing when the key is absent).
  JsonReader& reject(const std::string& key, const std::string& expected);

  bool has(const std::string& key) const;
  // The first error so far (unknown fields not yet checked).
  Status status() const { return error_.empty() ? Status::Ok() : Status(Error(error_)); }
  // The first error, or unknown fields ("unknown field 'x' (known: a, b, ...)").
  Status finish() const;

 private:
  bool take(const std::string& key, const nlohmann::json** value);
  void fail(const std::string& key, const nlohmann::json& value, const std::string& expected);
  template <typename T>
  JsonReader& wholeNumber(const std::string& key, T* out, long long lo, long long hi);

  const nlohmann::json& j_;
  std::string origin_;
  std::set<std::string> known_;
  std::string error_;
};

// Fails when an object of the JSON `text` names a key twice (parsers keep one silently), naming
// the key and its path; text that does not parse passes (the caller's parse reports it).
Status checkDuplicateKeys(const std::string& text, const std::string& origin);

// Whether `j` is an object whose `key` is the string `expected` / the whole number `expected`:
// false for a non-object, a missing key or another type (never throws, unlike json::value on
// a mistyped field). For the format and version fields of the project's own files.
bool jsonStringIs(const nlohmann::json& j, const std::string& key, const std::string& expected);
bool jsonIntegerIs(const nlohmann::json& j, const std::string& key, long long expected);
// j[key] of an object, else null (never throws).
const nlohmann::json& jsonFieldOrNull(const nlohmann::json& j, const std::string& key);

// A JSON value as short text for messages (strings quoted, long values cut, invalid UTF-8
// replaced): never throws.
std::string jsonValueText(const nlohmann::json& value);

}  // namespace mojo::engine
