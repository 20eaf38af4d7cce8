#include "app/cli/command_line.h"

#include <cstdio>
#include <filesystem>

#include "engine/io/text_parser.h"

namespace mojo::app {

std::string defaultText(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

using engine::Error;
using engine::Status;

int CommandFailure::operator()(const std::string& message, int code) const {
  std::fprintf(stderr, "mojo %s: %s\n", command, message.c_str());
  return code;
}

const OptionSpec* CommandLine::find(const std::string& name) const {
  for (const auto& s : specs_) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

Status CommandLine::parse(const std::vector<std::string>& args) {
  bool only_positional = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (only_positional || a.size() < 2 || a[0] != '-' || a == "-") {
      positional_.push_back(a);
      continue;
    }
    if (a == "--") {
      only_positional = true;
      continue;
    }
    if (a == "--help" || a == "-h") {
      help_ = true;
      continue;
    }
    if (a.compare(0, 2, "--") != 0)
      return Error("unknown option '" + a + "' (options start with --)");
    std::string name = a.substr(2), value;
    bool has_value = false;
    std::size_t eq = name.find('=');
    if (eq != std::string::npos) {
      value = name.substr(eq + 1);
      name.resize(eq);
      has_value = true;
    }
    const OptionSpec* spec = find(name);
    if (!spec) return Error("unknown option '--" + name + "' (see --help)");
    if (spec->value_name.empty()) {
      if (has_value) return Error("option '--" + name + "' takes no value");
      values_[name] = "1";
      continue;
    }
    if (!has_value) {
      if (i + 1 >= args.size())
        return Error("option '--" + name + "' needs a value " + spec->value_name);
      value = args[++i];
    }
    values_[name] = value;
  }
  return Status::Ok();
}

std::string CommandLine::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it != values_.end()) return it->second;
  const OptionSpec* s = find(name);
  return s ? s->default_value : "";
}

engine::Expected<double> CommandLine::getDouble(const std::string& name) const {
  double v = 0;
  std::string s = get(name);
  if (!engine::parseDouble(s, &v))
    return Error("option '--" + name + "': expected a number, got '" + s + "'");
  return v;
}

engine::Expected<long> CommandLine::getInt(const std::string& name) const {
  long v = 0;
  std::string s = get(name);
  if (!engine::parseLong(s, &v))
    return Error("option '--" + name + "': expected an integer, got '" + s + "'");
  return v;
}

std::string CommandLine::helpText() const {
  std::string out = "usage: " + usage_ + "\n\n" + summary_ + "\n";
  if (!specs_.empty()) out += "\noptions:\n";
  for (const auto& s : specs_) {
    std::string left = "  --" + s.name + (s.value_name.empty() ? "" : " " + s.value_name);
    if (left.size() < 24)
      left.append(24 - left.size(), ' ');
    else
      left += "\n" + std::string(24, ' ');
    out += left + s.help;
    if (!s.default_value.empty()) out += " (default: " + s.default_value + ")";
    out += "\n";
  }
  out += "  --help                show this help\n";
  return out;
}

std::string refuseExistingOutput(const std::string& path, bool force,
                                 const std::vector<std::string>& files_in_folder) {
  std::error_code ec;
  if (files_in_folder.empty()) {
    if (std::filesystem::is_directory(path, ec))
      return path + " is a folder (a file name is expected)";
    if (!force && std::filesystem::exists(path, ec))
      return path + " exists (use --force to replace it)";
    return "";
  }
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_directory(path, ec))
    return path + " is a file (a folder is expected)";
  if (force) return "";
  for (const auto& f : files_in_folder)
    if (std::filesystem::exists(path + "/" + f, ec))
      return path + "/" + f + " exists (use --force to replace it, or another folder)";
  return "";
}

std::vector<OptionSpec> joinSpecs(std::vector<std::vector<OptionSpec>> lists) {
  std::vector<OptionSpec> out;
  for (auto& l : lists) out.insert(out.end(), l.begin(), l.end());
  return out;
}

OptionSpec forceOption() { return {"force", "", "replace an existing output", ""}; }

}  // namespace mojo::app
