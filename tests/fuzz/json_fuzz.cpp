// libFuzzer target: JSON text as the engine reads it: marker layouts (MoSh format), the
// duplicate-key check and the typed field reader on arbitrary objects.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/body/marker_layout.h"
#include "engine/util/json_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)mojo::engine::parseMarkerLayout(text, "fuzz.json");
  (void)mojo::engine::checkDuplicateKeys(text, "fuzz.json");
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return 0;
  int n = 0;
  long l = 0;
  unsigned long u = 0;
  double x = 0;
  float f = 0;
  bool b = false;
  std::string s;
  std::vector<int> v;
  mojo::engine::JsonReader r(j, "fuzz.json");
  r.integer("n", &n, -5, 5)
      .integer("l", &l, 0, 1000000000000LL)
      .integer("u", &u, 0, 4294967295LL)
      .number("x", &x, -1, 1)
      .number("f", &f, 0, 10)
      .boolean("b", &b)
      .text("s", &s, {"a", "b"})
      .integers("v", &v, 0, 9, 4);
  (void)r.finish();
  (void)mojo::engine::jsonValueText(j);
  return 0;
}
