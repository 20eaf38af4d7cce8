// Options declared once. An options struct gets one table of fields; each field is declared in
// one line with its JSON key, the member it lives in, its type and range (or choices), its value
// name and help. The default is the member's initialiser (a default-constructed struct). From
// the table come:
//   - reading a JSON object into the struct (read, readJson: through engine::JsonReader, so every
//     field is typed and range-checked and unknown keys are errors naming the origin and field),
//   - writing it as JSON (writeJson: every field the table reads, in the table's order when the
//     object is ordered),
//   - the range part of validate() (checkRanges: "context: key: expected 1 to 50, got 51"), so
//     validate() keeps only its checks across fields,
//   - command-line flags: the flag is the key with '_' -> '-' (or withFlag), its value parsed from
//     text (setText) and its default shown in help from the struct (defaultText);
//     app/cli/command_line.h turns a table into `mojo` options (optionSpecs, applyOptions).
//
//   const OptionTable<Config>& configTable() {
//     static const OptionTable<Config> t = [] {
//       OptionTable<Config> t("config");
//       t.integer("epochs", &Config::epochs, 1, 100000, "N", "training epochs");
//       t.number("lr", &Config::lr, 1e-12, 1, "LR", "learning rate");
//       t.choice("device", &Config::device, {"cpu", "cuda"}, "DEV", "where to train");
//       t.boolean("mirror", &Config::mirror, "also mirrored windows");
//       return t;
//     }();
//     return t;
//   }
//
// Torch-free and light: nlohmann's forward declarations only; the work is in option_table.cpp.
#pragma once

#include <cstddef>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <utility>
#include <vector>

#include "engine/io/error.h"

namespace mojo::engine {

class JsonReader;

enum class OptionType {
  kBool,
  kInteger,   // int, long or unsigned long member
  kNumber,    // double or float member
  kText,      // any string
  kChoice,    // a string from `choices`
  kIntegers,  // std::vector<int>: a JSON array, "1,2,3" on a command line
  kCustom,    // text both ways through the field's own parse and print (JSON: a string)
};

// How a boolean appears on a command line.
enum class BoolFlag {
  kSwitch,   // --flag sets true
  kNegated,  // --flag sets false (name it "no-..." with withFlag)
  kOnOff,    // --flag on|off (also true/false, yes/no, 1/0)
};

// The member a field reads and writes in one struct: exactly one pointer is set.
struct OptionSlot {
  OptionSlot() = default;
  OptionSlot(bool* p) : boolean(p) {}               // NOLINT: implicit by design
  OptionSlot(int* p) : int32(p) {}                  // NOLINT
  OptionSlot(long* p) : int64(p) {}                 // NOLINT
  OptionSlot(unsigned long* p) : uint64(p) {}       // NOLINT
  OptionSlot(double* p) : float64(p) {}             // NOLINT
  OptionSlot(float* p) : float32(p) {}              // NOLINT
  OptionSlot(std::string* p) : text(p) {}           // NOLINT
  OptionSlot(std::vector<int>* p) : integers(p) {}  // NOLINT
  bool* boolean = nullptr;
  int* int32 = nullptr;
  long* int64 = nullptr;
  unsigned long* uint64 = nullptr;
  double* float64 = nullptr;
  float* float32 = nullptr;
  std::string* text = nullptr;
  std::vector<int>* integers = nullptr;
};

// Everything about one option but where it lives. The modifiers return the field, for
// `t.integer(...).withFlag("k")`.
struct OptionInfo {
  std::string key;         // the JSON key
  std::string flag;        // the command-line flag without "--" (default: key, '_' -> '-')
  std::string value_name;  // "K", "FILE"; "" for a switch
  std::string help;
  OptionType type = OptionType::kText;
  bool ranged = false;    // lo and hi apply (integers, numbers, each element of kIntegers);
  double lo = 0, hi = 0;  // inclusive; without a range: the member type's limits
  std::vector<std::string> choices;           // kChoice; the names of an enumeration (kCustom)
  std::size_t min_items = 0, max_items = 64;  // kIntegers
  BoolFlag bool_flag = BoolFlag::kSwitch;
  bool json_read = true, json_write = true;  // whether readJson / writeJson handle it

  OptionInfo& withFlag(std::string f) { return flag = std::move(f), *this; }
  OptionInfo& negated() { return bool_flag = BoolFlag::kNegated, *this; }
  OptionInfo& onOff() {
    bool_flag = BoolFlag::kOnOff;
    if (value_name.empty()) value_name = "on|off";
    return *this;
  }
  OptionInfo& items(std::size_t lo_items, std::size_t hi_items) {
    return min_items = lo_items, max_items = hi_items, *this;
  }
  OptionInfo& writeOnly() { return json_read = false, *this; }  // written, never read (a record)
  OptionInfo& notInJson() { return json_read = json_write = false, *this; }
};

// The type-erased work on one field (option_table.cpp); OptionTable calls these.
namespace option_detail {
void read(JsonReader& r, const OptionInfo& f, const OptionSlot& s);
void write(nlohmann::json* j, const OptionInfo& f, const OptionSlot& s);
void write(nlohmann::ordered_json* j, const OptionInfo& f, const OptionSlot& s);
Status checkRange(const OptionInfo& f, const OptionSlot& s);
// `name` is how a message names the field ("--samples", "samples").
Status parseText(const OptionInfo& f, const OptionSlot& s, const std::string& text,
                 const std::string& name);
std::string printText(const OptionInfo& f, const OptionSlot& s);  // "%g" numbers, "1,2" lists
std::string jsonText(const OptionInfo& f, const OptionSlot& s);   // JSON, strings unquoted
std::string flagOf(const std::string& key);                       // '_' -> '-'
Status readObject(const nlohmann::json& object, const std::string& origin,
                  const std::function<void(JsonReader&)>& fields);
std::string orList(const std::vector<std::string>& words);   // "a, b or c"
std::string barList(const std::vector<std::string>& words);  // "a|b|c"
// A JSON string, boolean or number as text ("walk.bvh", "true", "7", "0.25"); false otherwise.
bool scalarText(const nlohmann::json& value, std::string* text);
}  // namespace option_detail

template <typename S>
struct OptionField : OptionInfo {
  std::function<OptionSlot(S&)> slot;
  // kCustom: the member from text (the message names the field by `name`) and as text.
  std::function<Status(S&, const std::string& text, const std::string& name)> parse;
  std::function<std::string(const S&)> print;
};

template <typename S>
class OptionTable {
 public:
  using Field = OptionField<S>;
  using Slot = std::function<OptionSlot(S&)>;

  // `context` starts the messages of checkRanges ("train config"); "" for none.
  explicit OptionTable(std::string context = "") : context_(std::move(context)) {}

  // Declarations. A member pointer, or a function giving the slot (for nested members:
  // [](S& s) { return OptionSlot(&s.camera.yaw); }).
  template <typename M>
  OptionInfo& integer(const std::string& key, M S::*m, double lo, double hi,
                      const std::string& value_name, const std::string& help) {
    return ranged(add(key, OptionType::kInteger, member(m), value_name, help), lo, hi);
  }
  OptionInfo& integer(const std::string& key, Slot slot, double lo, double hi,
                      const std::string& value_name, const std::string& help) {
    return ranged(add(key, OptionType::kInteger, std::move(slot), value_name, help), lo, hi);
  }
  // Without a range of its own (its struct's validate() checks it): the member type's limits.
  template <typename M>
  OptionInfo& integer(const std::string& key, M S::*m, const std::string& value_name,
                      const std::string& help) {
    return add(key, OptionType::kInteger, member(m), value_name, help);
  }
  OptionInfo& integer(const std::string& key, Slot slot, const std::string& value_name,
                      const std::string& help) {
    return add(key, OptionType::kInteger, std::move(slot), value_name, help);
  }
  template <typename M>
  OptionInfo& number(const std::string& key, M S::*m, double lo, double hi,
                     const std::string& value_name, const std::string& help) {
    return ranged(add(key, OptionType::kNumber, member(m), value_name, help), lo, hi);
  }
  OptionInfo& number(const std::string& key, Slot slot, double lo, double hi,
                     const std::string& value_name, const std::string& help) {
    return ranged(add(key, OptionType::kNumber, std::move(slot), value_name, help), lo, hi);
  }
  template <typename M>
  OptionInfo& number(const std::string& key, M S::*m, const std::string& value_name,
                     const std::string& help) {
    return add(key, OptionType::kNumber, member(m), value_name, help);
  }
  OptionInfo& number(const std::string& key, Slot slot, const std::string& value_name,
                     const std::string& help) {
    return add(key, OptionType::kNumber, std::move(slot), value_name, help);
  }
  OptionInfo& boolean(const std::string& key, bool S::*m, const std::string& help) {
    return add(key, OptionType::kBool, member(m), "", help);
  }
  OptionInfo& boolean(const std::string& key, Slot slot, const std::string& help) {
    return add(key, OptionType::kBool, std::move(slot), "", help);
  }
  OptionInfo& text(const std::string& key, std::string S::*m, const std::string& value_name,
                   const std::string& help) {
    return add(key, OptionType::kText, member(m), value_name, help);
  }
  OptionInfo& choice(const std::string& key, std::string S::*m, std::vector<std::string> choices,
                     const std::string& value_name, const std::string& help) {
    OptionInfo& f = add(key, OptionType::kChoice, member(m), value_name, help);
    f.choices = std::move(choices);
    return f;
  }
  OptionInfo& integers(const std::string& key, std::vector<int> S::*m, double lo, double hi,
                       const std::string& value_name, const std::string& help) {
    return ranged(add(key, OptionType::kIntegers, member(m), value_name, help), lo, hi);
  }
  // A member of its own kind, as text both ways (an enum, a point "X,Y,Z").
  OptionInfo& custom(const std::string& key,
                     std::function<Status(S&, const std::string&, const std::string&)> parse,
                     std::function<std::string(const S&)> print, const std::string& value_name,
                     const std::string& help) {
    Field& f = static_cast<Field&>(add(key, OptionType::kCustom, nullptr, value_name, help));
    f.parse = std::move(parse);
    f.print = std::move(print);
    return f;
  }

  // An enum member from its names: {{"overlay", Layout::kOverlay}, ...} (JSON: one of the names;
  // text: "layout: expected overlay, lineup or grid, got \"x\""). The value name defaults to
  // "overlay|lineup|grid".
  template <typename E>
  OptionInfo& enumeration(const std::string& key, E S::*m,
                          std::vector<std::pair<std::string, E>> values,
                          const std::string& value_name, const std::string& help) {
    std::vector<std::string> names;
    for (const auto& v : values) names.push_back(v.first);
    auto parse = [m, values, names](S& s, const std::string& text, const std::string& name) {
      for (const auto& v : values)
        if (v.first == text) return s.*m = v.second, Status::Ok();
      return Status(
          Error(name + ": expected " + option_detail::orList(names) + ", got \"" + text + "\""));
    };
    auto print = [m, values](const S& s) {
      for (const auto& v : values)
        if (v.second == s.*m) return v.first;
      return std::string();
    };
    OptionInfo& f = custom(key, parse, print, value_name, help);
    f.choices = names;
    if (f.value_name.empty()) f.value_name = option_detail::barList(names);
    return f;
  }

  const std::vector<Field>& fields() const { return fields_; }
  const std::string& context() const { return context_; }
  const Field* find(const std::string& key) const {
    for (const auto& f : fields_)
      if (f.key == key) return &f;
    return nullptr;
  }
  const Field* findFlag(const std::string& flag) const {
    for (const auto& f : fields_)
      if (f.flag == flag) return &f;
    return nullptr;
  }

  // Every field the table reads, through `r` (the caller may declare more fields on it and
  // calls r.finish()). Absent fields keep the value in *s.
  void read(JsonReader& r, S* s) const {
    for (const auto& f : fields_) {
      if (!f.json_read) continue;
      if (f.type == OptionType::kCustom) {
        readCustom(r, f, s);
        continue;
      }
      option_detail::read(r, f, f.slot(*s));
    }
  }
  // `object`'s fields into *s: only the table's fields are allowed; errors name `origin`.
  Status readJson(const nlohmann::json& object, const std::string& origin, S* s) const {
    return option_detail::readObject(object, origin, [&](JsonReader& r) { read(r, s); });
  }
  template <typename Json>
  void writeJson(const S& s, Json* j) const {
    for (const auto& f : fields_) {
      if (!f.json_write) continue;
      if (f.type == OptionType::kCustom) {
        std::string text = f.print(s);
        option_detail::write(j, f, OptionSlot(&text));
        continue;
      }
      option_detail::write(j, f, slotOf(f, s));
    }
  }
  // Each field within its range or choices (and a list within its sizes): the first field that
  // is not, as "context: key: expected ..., got ...".
  Status checkRanges(const S& s) const {
    for (const auto& f : fields_) {
      if (f.type == OptionType::kCustom) continue;
      if (auto st = option_detail::checkRange(f, slotOf(f, s)); !st.ok())
        return context_.empty() ? st : Status(st.error().withContext(context_));
    }
    return Status::Ok();
  }
  // A value given as text (a command-line flag); typed but not range-checked (checkRanges).
  Status setText(const Field& f, const std::string& text, S* s, const std::string& name) const {
    if (f.type == OptionType::kCustom) return f.parse(*s, text, name);
    return option_detail::parseText(f, f.slot(*s), text, name);
  }
  // A value of a lenient JSON file (the Studio's settings) as the text a flag would give: "7", 7
  // and 7.0 are the same to a number field, "on" and true to a boolean. Typed through setText
  // (its message names the field by its key), not range-checked; arrays, objects and null are
  // refused ("\"key\": expected a string, number or boolean").
  Status setJson(const Field& f, const nlohmann::json& value, S* s) const {
    std::string text;
    if (!option_detail::scalarText(value, &text))
      return Error("\"" + f.key + "\": expected a string, number or boolean");
    return setText(f, text, s, f.key);
  }
  // The value as a command line's help shows it ("50", "0.001", "cpu", "on"); "" for a switch.
  std::string defaultText(const Field& f, const S& s) const {
    if (f.type == OptionType::kCustom) return f.print(s);
    return option_detail::printText(f, slotOf(f, s));
  }
  // The value as JSON text, strings without their quotes ("0.44999998807907104", "walk.bvh").
  std::string jsonText(const Field& f, const S& s) const {
    if (f.type == OptionType::kCustom) return f.print(s);
    return option_detail::jsonText(f, slotOf(f, s));
  }

 private:
  template <typename M>
  static Slot member(M S::*m) {
    return [m](S& s) { return OptionSlot(&(s.*m)); };
  }
  // Only read through: the slot of a const struct.
  static OptionSlot slotOf(const Field& f, const S& s) { return f.slot(const_cast<S&>(s)); }
  static OptionInfo& ranged(OptionInfo& f, double lo, double hi) {
    f.ranged = true, f.lo = lo, f.hi = hi;
    return f;
  }
  OptionInfo& add(const std::string& key, OptionType type, Slot slot, const std::string& value_name,
                  const std::string& help) {
    Field f;
    f.key = key;
    f.flag = option_detail::flagOf(key);
    f.type = type;
    f.value_name = value_name;
    f.help = help;
    f.slot = std::move(slot);
    fields_.push_back(std::move(f));
    return fields_.back();
  }
  void readCustom(JsonReader& r, const Field& f, S* s) const;

  std::string context_;
  std::vector<Field> fields_;
};

// A custom field in JSON: a string (one of its choices, if it has them), parsed by the field
// (its message names the origin).
namespace option_detail {
bool readCustomText(JsonReader& r, const OptionInfo& f, std::string* text);
void failCustom(JsonReader& r, const OptionInfo& f, const std::string& message);
}  // namespace option_detail

template <typename S>
void OptionTable<S>::readCustom(JsonReader& r, const Field& f, S* s) const {
  std::string text;
  if (!option_detail::readCustomText(r, f, &text)) return;
  if (auto st = f.parse(*s, text, f.key); !st.ok())
    option_detail::failCustom(r, f, st.error().message());
}

}  // namespace mojo::engine
