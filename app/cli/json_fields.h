// Checking a JSON config object's fields before use (through engine/util/json_reader.h, the one
// typed reader of every config): each known field's type and range, with
// messages naming the file, the field, the value found and what was expected.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/io/error.h"

namespace mojo::app {

enum class FieldKind {
  kString,
  kBool,
  kCount,   // a whole number >= 0 (below 2^53)
  kNumber,  // any finite number
  kArray,
  kObject,
  kAny,
};

// Every field of `object` must be in `fields` and of its kind. `where` names the file (and the
// place in it, e.g. "eval.json: run \"a\"").
engine::Status checkFields(const nlohmann::json& object,
                           const std::map<std::string, FieldKind>& fields,
                           const std::string& where);

}  // namespace mojo::app
