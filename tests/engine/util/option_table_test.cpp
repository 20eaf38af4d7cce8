// OptionTable: one declaration per field gives JSON reading (typed, ranged, unknown keys named),
// writing, the range part of validate(), values from text and the defaults a help shows.
#include "engine/util/option_table.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "engine/util/json_reader.h"

namespace mojo::engine {
namespace {

struct Inner {
  double weight = 0.5;
};

struct Demo {
  int epochs = 10;
  unsigned long seed = 1;
  long steps = 0;
  double lr = 1e-3;
  float alpha = 0.25f;
  bool mirror = false;
  bool dlow = true;
  std::string name = "run";
  std::string device = "cpu";
  std::vector<int> widths = {300, 200};
  Inner inner;
  int mode = 0;  // 0: "a", 1: "b", as text through a custom field
};

const OptionTable<Demo>& demoTable() {
  static const OptionTable<Demo> t = [] {
    OptionTable<Demo> t("demo");
    t.integer("epochs", &Demo::epochs, 1, 1000, "N", "epochs");
    t.integer("seed", &Demo::seed, 0, 4294967295.0, "S", "random seed");
    t.integer("max_steps", &Demo::steps, "N", "steps in all (0: no limit)");
    t.number("lr", &Demo::lr, 1e-12, 1, "LR", "learning rate");
    t.number("alpha", &Demo::alpha, 0.05, 1, "A", "opacity");
    t.boolean("mirror", &Demo::mirror, "mirrored copies");
    t.boolean("dlow", &Demo::dlow, "no DLow").withFlag("no-dlow").negated();
    t.text("name", &Demo::name, "NAME", "the run's name");
    t.choice("device", &Demo::device, {"cpu", "cuda"}, "DEV", "where to run");
    t.integers("widths", &Demo::widths, 1, 8192, "W,W", "layer widths").items(1, 4);
    t.number(
        "inner_weight", [](Demo& d) { return OptionSlot(&d.inner.weight); }, 0, 10, "W",
        "a nested member");
    t.custom(
        "mode",
        [](Demo& d, const std::string& v, const std::string& name) {
          if (v != "a" && v != "b") return Status(Error(name + ": expected a or b"));
          d.mode = v == "b";
          return Status::Ok();
        },
        [](const Demo& d) { return std::string(d.mode ? "b" : "a"); }, "a|b", "the mode");
    return t;
  }();
  return t;
}

Status readDemo(const std::string& text, Demo* d) {
  return demoTable().readJson(nlohmann::json::parse(text), "demo.json", d);
}

TEST(OptionTable, JsonRoundTrip) {
  Demo d;
  d.epochs = 7, d.seed = 4000000000UL, d.steps = 123456789012L, d.lr = 0.25, d.alpha = 0.5f;
  d.mirror = true, d.dlow = false, d.name = "x", d.device = "cuda", d.widths = {8, 9, 10};
  d.inner.weight = 2, d.mode = 1;
  nlohmann::json j;
  demoTable().writeJson(d, &j);
  EXPECT_EQ(j["epochs"], 7);
  EXPECT_EQ(j["seed"], 4000000000UL);
  EXPECT_EQ(j["mode"], "b");
  EXPECT_EQ(j["widths"], nlohmann::json({8, 9, 10}));
  Demo back;
  ASSERT_TRUE(readDemo(j.dump(), &back).ok()) << readDemo(j.dump(), &back).error().message();
  nlohmann::json again;
  demoTable().writeJson(back, &again);
  EXPECT_EQ(again, j);
  EXPECT_EQ(back.steps, 123456789012L);
  EXPECT_EQ(back.inner.weight, 2);
  EXPECT_FALSE(back.dlow);
  // Ordered JSON keeps the table's order.
  nlohmann::ordered_json o;
  demoTable().writeJson(Demo(), &o);
  EXPECT_EQ(o.begin().key(), "epochs");
  EXPECT_EQ(std::prev(o.end()).key(), "mode");
}

TEST(OptionTable, AbsentFieldsKeepTheirDefaults) {
  Demo d;
  ASSERT_TRUE(readDemo(R"({"epochs": 3.0})", &d).ok());
  EXPECT_EQ(d.epochs, 3);  // a whole number written as 3.0
  EXPECT_EQ(d.name, "run");
  EXPECT_EQ(d.widths, (std::vector<int>{300, 200}));
}

TEST(OptionTable, JsonErrorsNameTheFileAndTheField) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"epochs": 0})",
       "demo.json: field 'epochs' is 0, expected a whole number from 1 to 1000"},
      {R"({"epochs": true})", "field 'epochs' is true, expected a whole number"},
      {R"({"seed": -1})", "field 'seed' is -1"},
      {R"({"lr": "fast"})", "field 'lr' is \"fast\", expected a number from 1e-12 to 1"},
      {R"({"mirror": 1})", "field 'mirror' is 1, expected true or false"},
      {R"({"device": "tpu"})", "field 'device' is \"tpu\", expected one of 'cpu', 'cuda'"},
      {R"({"widths": [1, -2]})", "field 'widths'"},
      {R"({"mode": "c"})", "field 'mode' is \"c\", expected mode: expected a or b"},
      {R"({"epoch": 3})", "demo.json: unknown field 'epoch' (known: "},
  };
  for (const auto& [text, needle] : cases) {
    Demo d;
    auto st = readDemo(text, &d);
    ASSERT_FALSE(st.ok()) << text;
    EXPECT_NE(st.error().message().find(needle), std::string::npos)
        << text << " -> " << st.error().message();
  }
  Demo d;
  EXPECT_FALSE(demoTable().readJson(nlohmann::json::array(), "demo.json", &d).ok());
}

TEST(OptionTable, ReadThroughTheCallersReader) {
  // The caller may accept more fields than the table's on the same reader.
  const auto j = nlohmann::json::parse(R"({"epochs": 4, "comment": "x"})");
  JsonReader r(j, "demo.json");
  Demo d;
  demoTable().read(r, &d);
  r.any("comment");
  EXPECT_TRUE(r.finish().ok());
  EXPECT_EQ(d.epochs, 4);
}

TEST(OptionTable, RangesNameTheField) {
  EXPECT_TRUE(demoTable().checkRanges(Demo()).ok());
  Demo d;
  d.epochs = 0;
  auto st = demoTable().checkRanges(d);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().message(), "demo: epochs: expected 1 to 1000, got 0");
  d = Demo(), d.alpha = 2;
  EXPECT_EQ(demoTable().checkRanges(d).error().message(), "demo: alpha: expected 0.05 to 1, got 2");
  d = Demo(), d.device = "tpu";
  EXPECT_EQ(demoTable().checkRanges(d).error().message(),
            "demo: device: expected one of 'cpu', 'cuda', got 'tpu'");
  d = Demo(), d.widths = {};
  EXPECT_NE(demoTable().checkRanges(d).error().message().find("widths: expected 1 to 4 values"),
            std::string::npos);
  d = Demo(), d.lr = std::nan("");
  EXPECT_FALSE(demoTable().checkRanges(d).ok());
  d = Demo(), d.steps = -5;  // no range of its own: any long
  EXPECT_TRUE(demoTable().checkRanges(d).ok());
}

TEST(OptionTable, ValuesFromText) {
  const auto& t = demoTable();
  Demo d;
  ASSERT_TRUE(t.setText(*t.find("epochs"), "12", &d, "--epochs").ok());
  EXPECT_EQ(d.epochs, 12);
  ASSERT_TRUE(t.setText(*t.find("widths"), "4, 5,6", &d, "--widths").ok());
  EXPECT_EQ(d.widths, (std::vector<int>{4, 5, 6}));
  ASSERT_TRUE(t.setText(*t.find("mirror"), "on", &d, "--mirror").ok());
  EXPECT_TRUE(d.mirror);
  ASSERT_TRUE(t.setText(*t.find("mode"), "b", &d, "--mode").ok());
  EXPECT_EQ(d.mode, 1);
  auto bad = t.setText(*t.find("epochs"), "many", &d, "--epochs");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message(), "--epochs: expected a whole number, got \"many\"");
  EXPECT_FALSE(t.setText(*t.find("epochs"), "1.5", &d, "--epochs").ok());
  EXPECT_FALSE(t.setText(*t.find("epochs"), "99999999999", &d, "--epochs").ok());  // not an int
  EXPECT_FALSE(t.setText(*t.find("seed"), "-1", &d, "--seed").ok());
  EXPECT_FALSE(t.setText(*t.find("lr"), "nan", &d, "--lr").ok());
  EXPECT_FALSE(t.setText(*t.find("mirror"), "maybe", &d, "--mirror").ok());
  EXPECT_FALSE(t.setText(*t.find("mode"), "c", &d, "--mode").ok());
}

TEST(OptionTable, FlagsAndTheDefaultsAHelpShows) {
  const auto& t = demoTable();
  EXPECT_EQ(t.find("max_steps")->flag, "max-steps");  // '_' -> '-'
  EXPECT_EQ(t.findFlag("no-dlow")->key, "dlow");
  const Demo d;
  EXPECT_EQ(t.defaultText(*t.find("epochs"), d), "10");
  EXPECT_EQ(t.defaultText(*t.find("lr"), d), "0.001");
  EXPECT_EQ(t.defaultText(*t.find("alpha"), d), "0.25");
  EXPECT_EQ(t.defaultText(*t.find("device"), d), "cpu");
  EXPECT_EQ(t.defaultText(*t.find("widths"), d), "300,200");
  EXPECT_EQ(t.defaultText(*t.find("mirror"), d), "");  // a switch shows none
  EXPECT_EQ(t.defaultText(*t.find("mode"), d), "a");
  EXPECT_EQ(t.jsonText(*t.find("alpha"), d), "0.25");
  EXPECT_EQ(t.jsonText(*t.find("name"), d), "run");
  EXPECT_EQ(t.jsonText(*t.find("mirror"), d), "false");
}

enum class Shape { kDot, kLine, kGrid };

struct Lenient {
  Shape shape = Shape::kLine;
  int samples = 10;
  float speed = 1.0f;
  bool play = false;
  std::string clip;
};

const OptionTable<Lenient>& lenientTable() {
  static const OptionTable<Lenient> t = [] {
    OptionTable<Lenient> t;
    t.enumeration("shape", &Lenient::shape,
                  {{"dot", Shape::kDot}, {"line", Shape::kLine}, {"grid", Shape::kGrid}}, "",
                  "how samples are placed");
    t.integer("samples", &Lenient::samples, 1, 50, "K", "samples");
    t.number("speed", &Lenient::speed, 0.05, 8, "X", "playback speed");
    t.boolean("play", &Lenient::play, "start playing");
    t.text("clip", &Lenient::clip, "FILE", "the clip");
    return t;
  }();
  return t;
}

TEST(OptionTable, EnumerationsByName) {
  const auto& t = lenientTable();
  const auto& f = *t.find("shape");
  EXPECT_EQ(f.value_name, "dot|line|grid");  // from the names
  EXPECT_EQ(f.choices, (std::vector<std::string>{"dot", "line", "grid"}));
  Lenient l;
  EXPECT_EQ(t.defaultText(f, l), "line");
  ASSERT_TRUE(t.setText(f, "grid", &l, "--shape").ok());
  EXPECT_EQ(l.shape, Shape::kGrid);
  auto bad = t.setText(f, "spiral", &l, "shape");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message(), "shape: expected dot, line or grid, got \"spiral\"");
  EXPECT_EQ(l.shape, Shape::kGrid);  // unchanged
  // JSON: the name as a string, one of the choices.
  nlohmann::json j;
  t.writeJson(l, &j);
  EXPECT_EQ(j["shape"], "grid");
  Lenient back;
  ASSERT_TRUE(t.readJson(j, "l.json", &back).ok());
  EXPECT_EQ(back.shape, Shape::kGrid);
  auto st = t.readJson(nlohmann::json::parse(R"({"shape": "ring"})"), "l.json", &back);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().message(),
            "l.json: field 'shape' is \"ring\", expected one of 'dot', 'line', 'grid'");
  EXPECT_EQ(option_detail::orList({"a", "b"}), "a or b");
  EXPECT_EQ(option_detail::orList({"a"}), "a");
}

TEST(OptionTable, LenientJsonValuesAsText) {
  const auto& t = lenientTable();
  const auto set = [&](const char* key, const char* json, Lenient* l) {
    return t.setJson(*t.find(key), nlohmann::json::parse(json), l);
  };
  Lenient l;
  ASSERT_TRUE(set("samples", "\"7\"", &l).ok());  // a number as a string
  EXPECT_EQ(l.samples, 7);
  ASSERT_TRUE(set("samples", "8", &l).ok());
  EXPECT_EQ(l.samples, 8);
  ASSERT_TRUE(set("speed", "0.5", &l).ok());
  EXPECT_FLOAT_EQ(l.speed, 0.5f);
  ASSERT_TRUE(set("play", "\"on\"", &l).ok());
  EXPECT_TRUE(l.play);
  ASSERT_TRUE(set("play", "false", &l).ok());
  EXPECT_FALSE(l.play);
  ASSERT_TRUE(set("clip", "\"walk.bvh\"", &l).ok());
  EXPECT_EQ(l.clip, "walk.bvh");
  ASSERT_TRUE(set("shape", "\"dot\"", &l).ok());
  EXPECT_EQ(l.shape, Shape::kDot);
  ASSERT_TRUE(set("samples", "99", &l).ok());  // typed, not range-checked (checkRanges)
  EXPECT_FALSE(t.checkRanges(l).ok());
  auto bad = set("samples", "\"ten\"", &l);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message(), "samples: expected a whole number, got \"ten\"");
  bad = set("samples", "true", &l);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message(), "samples: expected a whole number, got \"true\"");
  bad = set("samples", "[1]", &l);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message(), "\"samples\": expected a string, number or boolean");
  EXPECT_FALSE(set("play", "2", &l).ok());
  EXPECT_FALSE(set("shape", "1", &l).ok());
}

}  // namespace
}  // namespace mojo::engine
