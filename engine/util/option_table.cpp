#include "engine/util/option_table.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>

#include "engine/io/text_parser.h"
#include "engine/util/json_reader.h"

namespace mojo::engine::option_detail {
namespace {

// The range of an integer field: its own, or its member type's (within what a double holds).
void integerRange(const OptionInfo& f, const OptionSlot& s, long long* lo, long long* hi) {
  if (f.ranged) {
    *lo = static_cast<long long>(f.lo), *hi = static_cast<long long>(f.hi);
    return;
  }
  constexpr long long kExact = (1LL << 53) - 1;  // JSON numbers beyond are not exact
  if (s.int32) {
    *lo = std::numeric_limits<int>::min(), *hi = std::numeric_limits<int>::max();
  } else if (s.uint64) {
    *lo = 0, *hi = kExact;
  } else {
    *lo = -kExact, *hi = kExact;
  }
}

void numberRange(const OptionInfo& f, double* lo, double* hi) {
  *lo = f.ranged ? f.lo : -std::numeric_limits<double>::max();
  *hi = f.ranged ? f.hi : std::numeric_limits<double>::max();
}

long long integerValue(const OptionSlot& s) {
  if (s.int32) return *s.int32;
  if (s.int64) return *s.int64;
  return static_cast<long long>(*s.uint64);
}

double numberValue(const OptionSlot& s) { return s.float64 ? *s.float64 : double(*s.float32); }

std::string gText(double v) {
  char t[32];
  std::snprintf(t, sizeof t, "%g", v);
  return t;
}

std::string choiceList(const std::vector<std::string>& choices) {
  std::string out;
  for (const auto& c : choices) out += (out.empty() ? "" : ", ") + ("'" + c + "'");
  return out;
}

template <typename Json>
Json jsonValue(const OptionInfo& f, const OptionSlot& s) {
  switch (f.type) {
    case OptionType::kBool:
      return *s.boolean;
    case OptionType::kInteger:
      if (s.uint64) return *s.uint64;
      return integerValue(s);
    case OptionType::kNumber:
      return numberValue(s);
    case OptionType::kIntegers:
      return *s.integers;
    default:
      return *s.text;
  }
}

}  // namespace

std::string flagOf(const std::string& key) {
  std::string flag = key;
  for (char& c : flag)
    if (c == '_') c = '-';
  return flag;
}

void read(JsonReader& r, const OptionInfo& f, const OptionSlot& s) {
  switch (f.type) {
    case OptionType::kBool:
      r.boolean(f.key, s.boolean);
      return;
    case OptionType::kInteger: {
      long long lo = 0, hi = 0;
      integerRange(f, s, &lo, &hi);
      if (s.int32) r.integer(f.key, s.int32, lo, hi);
      if (s.int64) r.integer(f.key, s.int64, lo, hi);
      if (s.uint64) r.integer(f.key, s.uint64, lo, hi);
      return;
    }
    case OptionType::kNumber: {
      double lo = 0, hi = 0;
      numberRange(f, &lo, &hi);
      if (s.float64) r.number(f.key, s.float64, lo, hi);
      if (s.float32) r.number(f.key, s.float32, lo, hi);
      return;
    }
    case OptionType::kText:
      r.text(f.key, s.text);
      return;
    case OptionType::kChoice:
      r.text(f.key, s.text, f.choices);
      return;
    case OptionType::kIntegers: {
      const long long lo =
          f.ranged ? static_cast<long long>(f.lo) : std::numeric_limits<int>::min();
      const long long hi =
          f.ranged ? static_cast<long long>(f.hi) : std::numeric_limits<int>::max();
      r.integers(f.key, s.integers, lo, hi, f.max_items);
      return;
    }
    case OptionType::kCustom:
      return;  // OptionTable::readCustom
  }
}

void write(nlohmann::json* j, const OptionInfo& f, const OptionSlot& s) {
  (*j)[f.key] = jsonValue<nlohmann::json>(f, s);
}

void write(nlohmann::ordered_json* j, const OptionInfo& f, const OptionSlot& s) {
  (*j)[f.key] = jsonValue<nlohmann::ordered_json>(f, s);
}

Status checkRange(const OptionInfo& f, const OptionSlot& s) {
  switch (f.type) {
    case OptionType::kInteger: {
      if (!f.ranged) return Status::Ok();
      const long long v = integerValue(s);
      if (v < static_cast<long long>(f.lo) || v > static_cast<long long>(f.hi) ||
          (s.uint64 && *s.uint64 > static_cast<unsigned long>(f.hi)))
        return Error(f.key + ": expected " + gText(f.lo) + " to " + gText(f.hi) + ", got " +
                     (s.uint64 ? std::to_string(*s.uint64) : std::to_string(v)));
      return Status::Ok();
    }
    case OptionType::kNumber: {
      const double v = numberValue(s);
      double lo = 0, hi = 0;
      numberRange(f, &lo, &hi);
      if (!(std::isfinite(v) && v >= lo && v <= hi))
        return Error(f.key + ": expected " +
                     (f.ranged ? gText(f.lo) + " to " + gText(f.hi) : std::string("a number")) +
                     ", got " + gText(v));
      return Status::Ok();
    }
    case OptionType::kChoice:
      for (const auto& c : f.choices)
        if (*s.text == c) return Status::Ok();
      return Error(f.key + ": expected one of " + choiceList(f.choices) + ", got '" + *s.text +
                   "'");
    case OptionType::kIntegers: {
      const auto& v = *s.integers;
      if (v.size() < f.min_items || v.size() > f.max_items)
        return Error(f.key + ": expected " + std::to_string(f.min_items) + " to " +
                     std::to_string(f.max_items) + " values, got " + std::to_string(v.size()));
      for (int x : v)
        if (f.ranged && (x < f.lo || x > f.hi))
          return Error(f.key + ": expected values from " + gText(f.lo) + " to " + gText(f.hi) +
                       ", got " + std::to_string(x));
      return Status::Ok();
    }
    default:
      return Status::Ok();
  }
}

Status parseText(const OptionInfo& f, const OptionSlot& s, const std::string& text,
                 const std::string& name) {
  const std::string got = ", got \"" + text + "\"";
  switch (f.type) {
    case OptionType::kBool:
      if (text == "true" || text == "on" || text == "1" || text == "yes")
        return *s.boolean = true, Status::Ok();
      if (text == "false" || text == "off" || text == "0" || text == "no")
        return *s.boolean = false, Status::Ok();
      return Error(name + ": expected true or false (on/off)" + got);
    case OptionType::kInteger: {
      // A value of the member's type (the field's range proper is checkRanges').
      long v = 0;
      const bool ok = parseLong(text, &v) &&
                      (!s.int32 || (v >= std::numeric_limits<int>::min() &&
                                    v <= std::numeric_limits<int>::max())) &&
                      (!s.uint64 || v >= 0);
      if (!ok)
        return Error(name + ": expected a whole number" +
                     (s.uint64 ? std::string(" >= 0") : std::string()) + got);
      if (s.int32) *s.int32 = static_cast<int>(v);
      if (s.int64) *s.int64 = v;
      if (s.uint64) *s.uint64 = static_cast<unsigned long>(v);
      return Status::Ok();
    }
    case OptionType::kNumber: {
      double v = 0;
      if (!parseDouble(text, &v)) return Error(name + ": expected a number" + got);
      if (s.float64) *s.float64 = v;
      if (s.float32) *s.float32 = static_cast<float>(v);
      return Status::Ok();
    }
    case OptionType::kIntegers: {
      std::vector<int> out;
      std::size_t start = 0;
      while (start <= text.size()) {
        const std::size_t end = std::min(text.find(',', start), text.size());
        long v = 0;
        if (!parseLong(trim(std::string_view(text).substr(start, end - start)), &v) ||
            v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
          return Error(name + ": expected whole numbers separated by commas" + got);
        out.push_back(static_cast<int>(v));
        start = end + 1;
      }
      *s.integers = out;
      return Status::Ok();
    }
    default:
      *s.text = text;  // choices: checkRanges
      return Status::Ok();
  }
}

std::string printText(const OptionInfo& f, const OptionSlot& s) {
  switch (f.type) {
    case OptionType::kBool:
      if (f.bool_flag == BoolFlag::kOnOff) return *s.boolean ? "on" : "off";
      return "";
    case OptionType::kInteger:
      return s.uint64 ? std::to_string(*s.uint64) : std::to_string(integerValue(s));
    case OptionType::kNumber:
      return gText(numberValue(s));
    case OptionType::kIntegers: {
      std::string out;
      for (int x : *s.integers) out += (out.empty() ? "" : ",") + std::to_string(x);
      return out;
    }
    default:
      return *s.text;
  }
}

std::string jsonText(const OptionInfo& f, const OptionSlot& s) {
  if (f.type == OptionType::kText || f.type == OptionType::kChoice) return *s.text;
  return jsonValue<nlohmann::json>(f, s).dump(-1, ' ', false,
                                              nlohmann::json::error_handler_t::replace);
}

Status readObject(const nlohmann::json& object, const std::string& origin,
                  const std::function<void(JsonReader&)>& fields) {
  JsonReader r(object, origin);
  fields(r);
  return r.finish();
}

std::string orList(const std::vector<std::string>& words) {
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i)
    out += (i == 0 ? "" : i + 1 == words.size() ? " or " : ", ") + words[i];
  return out;
}

std::string barList(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : "|") + w;
  return out;
}

bool scalarText(const nlohmann::json& value, std::string* text) {
  if (value.is_string())
    *text = value.get<std::string>();
  else if (value.is_boolean())
    *text = value.get<bool>() ? "true" : "false";
  else if (value.is_number_unsigned())
    *text = std::to_string(value.get<unsigned long long>());
  else if (value.is_number_integer())
    *text = std::to_string(value.get<long long>());
  else if (value.is_number())
    *text = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  else
    return false;
  return true;
}

bool readCustomText(JsonReader& r, const OptionInfo& f, std::string* text) {
  if (!r.has(f.key)) {
    r.any(f.key);
    return false;
  }
  r.text(f.key, text, f.choices);
  return r.status().ok();
}

void failCustom(JsonReader& r, const OptionInfo& f, const std::string& message) {
  r.reject(f.key, message);
}

}  // namespace mojo::engine::option_detail
