#include "engine/util/json_reader.h"

#include <cmath>
#include <cstdio>

namespace mojo::engine {

std::string jsonValueText(const nlohmann::json& value) {
  std::string t = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (t.size() > 60) t = t.substr(0, 57) + "...";
  return t;
}

Status checkDuplicateKeys(const std::string& text, const std::string& origin) {
  std::vector<std::set<std::string>> keys;  // one set per open object
  std::vector<std::string> path;
  std::string duplicate;
  nlohmann::json::parser_callback_t cb = [&](int /*depth*/, nlohmann::json::parse_event_t event,
                                             nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (event == E::object_start) keys.emplace_back();
    if (event == E::object_end && !keys.empty()) keys.pop_back();
    if (event == E::key && !keys.empty() && duplicate.empty()) {
      const std::string k = parsed.get<std::string>();
      if (!keys.back().insert(k).second) duplicate = k;
    }
    return true;
  };
  const nlohmann::json whole = nlohmann::json::parse(text, cb, false);
  (void)whole;
  if (duplicate.empty()) return Status::Ok();
  std::string key = jsonValueText(nlohmann::json(duplicate));
  key = key.size() >= 2 ? key.substr(1, key.size() - 2) : key;  // without the JSON quotes
  return Error(origin + ": the key '" + key +
               "' appears twice in one object (a JSON parser would keep only one)");
}

JsonReader::JsonReader(const nlohmann::json& object, std::string origin)
    : j_(object), origin_(std::move(origin)) {
  if (!j_.is_object()) error_ = origin_ + ": expected a JSON object, got " + jsonValueText(j_);
}

bool JsonReader::take(const std::string& key, const nlohmann::json** value) {
  known_.insert(key);
  if (!error_.empty() || !j_.is_object()) return false;
  auto it = j_.find(key);
  if (it == j_.end()) return false;
  *value = &*it;
  return true;
}

void JsonReader::fail(const std::string& key, const nlohmann::json& value,
                      const std::string& expected) {
  if (error_.empty())
    error_ =
        origin_ + ": field '" + key + "' is " + jsonValueText(value) + ", expected " + expected;
}

template <typename T>
JsonReader& JsonReader::wholeNumber(const std::string& key, T* out, long long lo, long long hi) {
  const nlohmann::json* v = nullptr;
  if (!take(key, &v)) return *this;
  const std::string expected =
      "a whole number from " + std::to_string(lo) + " to " + std::to_string(hi);
  if (v->is_number_integer() || v->is_number_unsigned()) {
    // Unsigned values above LLONG_MAX are out of every range here.
    if (v->is_number_unsigned() && v->get<std::uint64_t>() > std::uint64_t(hi))
      return fail(key, *v, expected), *this;
    const long long x = v->get<long long>();
    if (x < lo || x > hi) return fail(key, *v, expected), *this;
    *out = static_cast<T>(x);
    return *this;
  }
  if (v->is_number_float()) {
    const double x = v->get<double>();
    if (std::isfinite(x) && x == std::floor(x) && x >= double(lo) && x <= double(hi)) {
      *out = static_cast<T>(x);  // 3.0 is 3
      return *this;
    }
  }
  fail(key, *v, expected);
  return *this;
}

JsonReader& JsonReader::integer(const std::string& key, int* out, long long lo, long long hi) {
  return wholeNumber(key, out, lo, hi);
}
JsonReader& JsonReader::integer(const std::string& key, long* out, long long lo, long long hi) {
  return wholeNumber(key, out, lo, hi);
}
JsonReader& JsonReader::integer(const std::string& key, unsigned long* out, long long lo,
                                long long hi) {
  return wholeNumber(key, out, lo < 0 ? 0 : lo, hi);
}

JsonReader& JsonReader::number(const std::string& key, double* out, double lo, double hi) {
  const nlohmann::json* v = nullptr;
  if (!take(key, &v)) return *this;
  if (v->is_number() && std::isfinite(v->get<double>()) && v->get<double>() >= lo &&
      v->get<double>() <= hi) {
    *out = v->get<double>();
    return *this;
  }
  char range[96];
  std::snprintf(range, sizeof range, "a number from %g to %g", lo, hi);
  fail(key, *v, range);
  return *this;
}

JsonReader& JsonReader::number(const std::string& key, float* out, double lo, double hi) {
  double d = *out;
  const bool present = has(key);
  number(key, &d, lo, hi);
  if (present && error_.empty()) *out = static_cast<float>(d);
  return *this;
}

JsonReader& JsonReader::boolean(const std::string& key, bool* out) {
  const nlohmann::json* v = nullptr;
  if (!take(key, &v)) return *this;
  if (v->is_boolean())
    *out = v->get<bool>();
  else
    fail(key, *v, "true or false");
  return *this;
}

JsonReader& JsonReader::text(const std::string& key, std::string* out,
                             const std::vector<std::string>& choices) {
  const nlohmann::json* v = nullptr;
  if (!take(key, &v)) return *this;
  std::string options;
  for (const auto& c : choices) options += (options.empty() ? "" : ", ") + ("'" + c + "'");
  if (!v->is_string())
    return fail(key, *v, choices.empty() ? "a string" : "one of " + options), *this;
  const std::string s = v->get<std::string>();
  if (!choices.empty()) {
    bool ok = false;
    for (const auto& c : choices) ok = ok || c == s;
    if (!ok) return fail(key, *v, "one of " + options), *this;
  }
  *out = s;
  return *this;
}

JsonReader& JsonReader::integers(const std::string& key, std::vector<int>* out, long long lo,
                                 long long hi, std::size_t max_size) {
  const nlohmann::json* v = nullptr;
  if (!take(key, &v)) return *this;
  const std::string expected = "an array of up to " + std::to_string(max_size) +
                               " whole numbers from " + std::to_string(lo) + " to " +
                               std::to_string(hi);
  if (!v->is_array() || v->size() > max_size) return fail(key, *v, expected), *this;
  std::vector<int> got;
  for (const auto& e : *v) {
    if (!(e.is_number_integer() || e.is_number_unsigned())) return fail(key, *v, expected), *this;
    if (e.is_number_unsigned() && e.get<std::uint64_t>() > std::uint64_t(hi))
      return fail(key, *v, expected), *this;
    const long long x = e.get<long long>();
    if (x < lo || x > hi) return fail(key, *v, expected), *this;
    got.push_back(static_cast<int>(x));
  }
  *out = got;
  return *this;
}

JsonReader& JsonReader::array(const std::string& key) {
  const nlohmann::json* v = nullptr;
  if (take(key, &v) && !v->is_array()) fail(key, *v, "an array");
  return *this;
}

JsonReader& JsonReader::object(const std::string& key) {
  const nlohmann::json* v = nullptr;
  if (take(key, &v) && !v->is_object()) fail(key, *v, "an object");
  return *this;
}

JsonReader& JsonReader::any(const std::string& key) {
  known_.insert(key);
  return *this;
}

JsonReader& JsonReader::reject(const std::string& key, const std::string& expected) {
  known_.insert(key);
  if (j_.is_object() && j_.contains(key)) fail(key, j_.at(key), expected);
  return *this;
}

bool JsonReader::has(const std::string& key) const { return j_.is_object() && j_.contains(key); }

Status JsonReader::finish() const {
  if (!error_.empty()) return Error(error_);
  for (auto it = j_.begin(); it != j_.end(); ++it) {
    if (known_.count(it.key())) continue;
    std::string names;
    for (const auto& k : known_) names += (names.empty() ? "" : ", ") + k;
    std::string key =
        nlohmann::json(it.key()).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    key = key.substr(1, key.size() - 2);  // without the JSON quotes
    return Error(origin_ + ": unknown field '" + key + "' (known: " + names + ")");
  }
  return Status::Ok();
}

bool jsonStringIs(const nlohmann::json& j, const std::string& key, const std::string& expected) {
  if (!j.is_object()) return false;
  const auto it = j.find(key);
  return it != j.end() && it->is_string() && it->get<std::string>() == expected;
}

bool jsonIntegerIs(const nlohmann::json& j, const std::string& key, long long expected) {
  if (!j.is_object()) return false;
  const auto it = j.find(key);
  return it != j.end() && it->is_number_integer() && it->get<long long>() == expected;
}

const nlohmann::json& jsonFieldOrNull(const nlohmann::json& j, const std::string& key) {
  static const nlohmann::json null;
  if (!j.is_object()) return null;
  const auto it = j.find(key);
  return it == j.end() ? null : *it;
}

}  // namespace mojo::engine
