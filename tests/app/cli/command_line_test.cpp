// CommandLine with options generated from an OptionTable: flags, help defaults from the struct,
// values applied and parse errors naming the flag.
#include "app/cli/command_line.h"

#include <gtest/gtest.h>

namespace mojo::app {
namespace {

struct Demo {
  int samples = 50;
  double radius = 0.012;
  bool projection = true;
  bool dlow = true;
  bool mirror = false;
  std::string units = "auto";
  unsigned long seed = 0;
};

const engine::OptionTable<Demo>& demoTable() {
  static const engine::OptionTable<Demo> t = [] {
    engine::OptionTable<Demo> t("demo");
    t.integer("samples", &Demo::samples, 1, 1000, "K", "number of futures");
    t.number("marker_radius", &Demo::radius, 1e-6, 1, "M", "sphere radius in metres");
    t.boolean("projection", &Demo::projection, "recursive projection").onOff();
    t.boolean("dlow", &Demo::dlow, "sample every band from N(0, I)").withFlag("no-dlow").negated();
    t.boolean("mirror", &Demo::mirror, "mirrored copies");
    t.text("units", &Demo::units, "UNIT", "length unit");
    t.integer("seed", &Demo::seed, 0, 4294967295.0, "S", "random seed");
    return t;
  }();
  return t;
}

CommandLine demoLine() {
  return CommandLine("demo [options]", "A demo.",
                     joinSpecs({{{"out", "FILE", "the output", ""}}, optionSpecs(demoTable())}));
}

TEST(CommandLineOptions, HelpShowsTheStructsDefaults) {
  const std::string help = demoLine().helpText();
  EXPECT_NE(help.find("--out FILE"), std::string::npos) << help;
  EXPECT_NE(help.find("--samples K           number of futures (default: 50)"), std::string::npos)
      << help;
  EXPECT_NE(help.find("--marker-radius M     sphere radius in metres (default: 0.012)"),
            std::string::npos)
      << help;
  EXPECT_NE(help.find("--projection on|off   recursive projection (default: on)"),
            std::string::npos)
      << help;
  EXPECT_NE(help.find("--no-dlow             sample every band from N(0, I)\n"), std::string::npos)
      << help;
  EXPECT_NE(help.find("(default: auto)"), std::string::npos) << help;
  // Another struct's defaults, and a subset of the fields.
  Demo other;
  other.samples = 10;
  const auto specs = optionSpecs(demoTable(), {"samples", "seed"}, other);
  ASSERT_EQ(specs.size(), 2u);
  EXPECT_EQ(specs[0].default_value, "10");
  EXPECT_EQ(specs[1].name, "seed");
  EXPECT_TRUE(overrideSpecs(demoTable(), {"samples"})[0].default_value.empty());
}

TEST(CommandLineOptions, FlagsSetTheStruct) {
  CommandLine cl = demoLine();
  ASSERT_TRUE(cl.parse({"--samples", "7", "--marker-radius=0.02", "--projection", "off",
                        "--no-dlow", "--mirror", "--out", "x"})
                  .ok());
  Demo d;
  ASSERT_TRUE(applyOptions(cl, demoTable(), &d).ok());
  EXPECT_EQ(d.samples, 7);
  EXPECT_DOUBLE_EQ(d.radius, 0.02);
  EXPECT_FALSE(d.projection);
  EXPECT_FALSE(d.dlow);
  EXPECT_TRUE(d.mirror);
  EXPECT_EQ(d.units, "auto");  // not given: the struct's
  // Only the keys asked for.
  Demo only;
  ASSERT_TRUE(applyOptions(cl, demoTable(), &only, {"samples"}).ok());
  EXPECT_EQ(only.samples, 7);
  EXPECT_TRUE(only.dlow);
}

TEST(CommandLineOptions, BadValuesNameTheFlag) {
  CommandLine cl = demoLine();
  ASSERT_TRUE(cl.parse({"--samples", "many"}).ok());
  Demo d;
  auto st = applyOptions(cl, demoTable(), &d);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().message(), "option '--samples': expected a whole number, got \"many\"");
  CommandLine range = demoLine();
  ASSERT_TRUE(range.parse({"--samples", "0"}).ok());
  ASSERT_TRUE(applyOptions(range, demoTable(), &d).ok());  // typed here, ranged by validate
  EXPECT_EQ(demoTable().checkRanges(d).error().message(),
            "demo: samples: expected 1 to 1000, got 0");
  CommandLine seed = demoLine();
  ASSERT_TRUE(seed.parse({"--seed", "-1"}).ok());
  EXPECT_FALSE(applyOptions(seed, demoTable(), &d).ok());
  CommandLine onoff = demoLine();
  ASSERT_TRUE(onoff.parse({"--projection", "sometimes"}).ok());
  EXPECT_FALSE(applyOptions(onoff, demoTable(), &d).ok());
  EXPECT_FALSE(demoLine().parse({"--no-dlow=1"}).ok());  // a switch takes no value
}

}  // namespace
}  // namespace mojo::app
