#include "app/cli/json_fields.h"

#include "engine/util/json_reader.h"

namespace mojo::app {

// The kinds map onto the one typed reader (engine/util/json_reader.h), so every config file
// reports a wrong field the same way.
engine::Status checkFields(const nlohmann::json& object,
                           const std::map<std::string, FieldKind>& fields,
                           const std::string& where) {
  if (!object.is_object()) return engine::Error(where + ": expected a JSON object");
  engine::JsonReader r(object, where);
  std::string text;
  bool flag = false;
  unsigned long count = 0;
  double number = 0;
  for (const auto& [key, kind] : fields) {
    switch (kind) {
      case FieldKind::kString:
        r.text(key, &text);
        break;
      case FieldKind::kBool:
        r.boolean(key, &flag);
        break;
      case FieldKind::kCount:
        r.integer(key, &count, 0, (1LL << 53) - 1);
        break;
      case FieldKind::kNumber:
        r.number(key, &number, -1.79e308, 1.79e308);
        break;
      case FieldKind::kArray:
        r.array(key);
        break;
      case FieldKind::kObject:
        r.object(key);
        break;
      case FieldKind::kAny:
        r.any(key);
        break;
    }
  }
  return r.finish();
}

}  // namespace mojo::app
