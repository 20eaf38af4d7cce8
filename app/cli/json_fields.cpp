#include "app/cli/json_fields.h"

#include <cmath>

namespace mojo::app {

namespace {

const char* kindName(FieldKind k) {
  switch (k) {
    case FieldKind::kString:
      return "a string";
    case FieldKind::kBool:
      return "true or false";
    case FieldKind::kCount:
      return "a whole number >= 0";
    case FieldKind::kNumber:
      return "a number";
    case FieldKind::kArray:
      return "an array";
    case FieldKind::kObject:
      return "an object";
    case FieldKind::kAny:
      return "any value";
  }
  return "?";
}

bool matches(const nlohmann::json& v, FieldKind k) {
  switch (k) {
    case FieldKind::kString:
      return v.is_string();
    case FieldKind::kBool:
      return v.is_boolean();
    case FieldKind::kCount: {
      if (v.is_number_unsigned()) return v.get<unsigned long long>() < (1ull << 53);
      if (v.is_number_integer()) return v.get<long long>() >= 0;
      return false;
    }
    case FieldKind::kNumber:
      return v.is_number() && std::isfinite(v.get<double>());
    case FieldKind::kArray:
      return v.is_array();
    case FieldKind::kObject:
      return v.is_object();
    case FieldKind::kAny:
      return true;
  }
  return false;
}

}  // namespace

engine::Status checkFields(const nlohmann::json& object,
                           const std::map<std::string, FieldKind>& fields,
                           const std::string& where) {
  if (!object.is_object()) return engine::Error(where + ": expected a JSON object");
  for (auto it = object.begin(); it != object.end(); ++it) {
    auto f = fields.find(it.key());
    if (f == fields.end()) return engine::Error(where + ": unknown field '" + it.key() + "'");
    if (!matches(*it, f->second)) {
      std::string shown = it->dump();
      if (shown.size() > 40) shown = shown.substr(0, 37) + "...";
      return engine::Error(where + ": field '" + it.key() + "' is " + shown + ", expected " +
                           kindName(f->second));
    }
  }
  return engine::Status::Ok();
}

}  // namespace mojo::app
