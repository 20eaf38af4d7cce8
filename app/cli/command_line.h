// A small command-line parser for the `mojo` subcommands: --name value, --name=value, flags,
// positional arguments, and a generated --help text.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "engine/io/error.h"
#include "engine/util/option_table.h"

namespace mojo::app {

// How every `mojo` command reports a failure: "mojo COMMAND: message" on stderr, and the exit
// code it returns (1: the input or the work failed, 2: the command line is wrong). Each command
// declares one: `const CommandFailure fail{"export"};` ... `return fail(message, 2);`.
struct CommandFailure {
  const char* command;
  int operator()(const std::string& message, int code = 1) const;
};

// A default value as an option's help shows it, from the options struct that owns the default
// (e.g. defaultText(model::PredictOptions().samples)), so the CLI does not repeat it as a
// string: whole numbers as they are, others in %g.
std::string defaultText(double value);

struct OptionSpec {
  std::string name;        // "units" for --units
  std::string value_name;  // "UNIT"; empty for a flag
  std::string help;
  std::string default_value;
};

// The output policy of every command: an existing output (a file, or for a folder output any
// of the files the command writes there) is replaced only with --force. Returns "" when the
// command may write, else the message to fail with (exit 2).
std::string refuseExistingOutput(const std::string& path, bool force,
                                 const std::vector<std::string>& files_in_folder = {});

// The --force option of the commands above.
OptionSpec forceOption();

class CommandLine {
 public:
  CommandLine(std::string usage, std::string summary, std::vector<OptionSpec> options)
      : usage_(std::move(usage)), summary_(std::move(summary)), specs_(std::move(options)) {}

  // Parses argv (without the program and subcommand names). --help sets helpRequested().
  engine::Status parse(const std::vector<std::string>& args);

  bool helpRequested() const { return help_; }
  std::string helpText() const;
  const std::vector<std::string>& positional() const { return positional_; }
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::string get(const std::string& name) const;  // the value or its default
  engine::Expected<double> getDouble(const std::string& name) const;
  engine::Expected<long> getInt(const std::string& name) const;

 private:
  const OptionSpec* find(const std::string& name) const;
  std::string usage_, summary_;
  std::vector<OptionSpec> specs_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> positional_;
  bool help_ = false;
};

// The options of a struct's table (engine/util/option_table.h) as `mojo` options: the fields
// of `keys` (all when empty) in the table's order, each with its flag, value name, help and the
// default of `defaults` (a default-constructed struct unless the command starts from others).
template <typename S>
std::vector<OptionSpec> optionSpecs(const engine::OptionTable<S>& table,
                                    const std::vector<std::string>& keys = {},
                                    const S& defaults = S()) {
  std::vector<OptionSpec> specs;
  for (const auto& f : table.fields()) {
    bool wanted = keys.empty();
    for (const auto& k : keys) wanted = wanted || k == f.key;
    if (!wanted) continue;
    specs.push_back({f.flag, f.value_name, f.help, table.defaultText(f, defaults)});
  }
  return specs;
}

// The same without defaults: options that override a file's values (mojo train CONFIG).
template <typename S>
std::vector<OptionSpec> overrideSpecs(const engine::OptionTable<S>& table,
                                      const std::vector<std::string>& keys) {
  std::vector<OptionSpec> specs = optionSpecs(table, keys);
  for (auto& s : specs) s.default_value.clear();
  return specs;
}

// Lists of options one after the other.
std::vector<OptionSpec> joinSpecs(std::vector<std::vector<OptionSpec>> lists);

// The options of `keys` (all when empty) given on the command line into *s: switches set their
// value, the others are parsed from their text ("option '--samples': expected a whole number,
// got \"x\""). Ranges are left to the struct's validate() (OptionTable::checkRanges).
template <typename S>
engine::Status applyOptions(const CommandLine& cl, const engine::OptionTable<S>& table, S* s,
                            const std::vector<std::string>& keys = {}) {
  for (const auto& f : table.fields()) {
    bool wanted = keys.empty();
    for (const auto& k : keys) wanted = wanted || k == f.key;
    if (!wanted || !cl.has(f.flag)) continue;
    if (f.type == engine::OptionType::kBool && f.bool_flag != engine::BoolFlag::kOnOff) {
      MOJO_RETURN_IF_ERROR(table.setText(
          f, f.bool_flag == engine::BoolFlag::kSwitch ? "true" : "false", s, "--" + f.flag));
      continue;
    }
    MOJO_RETURN_IF_ERROR(table.setText(f, cl.get(f.flag), s, "option '--" + f.flag + "'"));
  }
  return engine::Status::Ok();
}

}  // namespace mojo::app
