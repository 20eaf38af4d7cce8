#include "model/checkpoint.h"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "engine/io/file_io.h"
#include "engine/io/temp_file.h"

namespace mojo::model {

namespace {

// A LibTorch exception as one line: without the C++ backtrace c10::Error carries.
std::string oneLine(const std::exception& e) {
  const auto* c10 = dynamic_cast<const c10::Error*>(&e);
  std::string m = c10 ? c10->what_without_backtrace() : e.what();
  m = m.substr(0, m.find('\n'));
  return m.size() > 200 ? m.substr(0, 197) + "..." : m;
}

}  // namespace

using engine::Error;

engine::Status saveModelFile(
    const std::string& path, const std::string& meta_json,
    const std::vector<std::pair<std::string, const torch::nn::Module*>>& modules,
    torch::optim::Optimizer* optimizer) {
  try {
    torch::serialize::OutputArchive archive;
    archive.write("meta", c10::IValue(meta_json));
    for (const auto& [name, module] : modules) {
      torch::serialize::OutputArchive m;
      module->save(m);
      archive.write(name, m);
    }
    if (optimizer) {
      torch::serialize::OutputArchive o;
      optimizer->save(o);
      archive.write("optimizer", o);
    }
    // Created exclusively beside the file, removed on failure and on SIGINT/SIGTERM.
    auto tmp = engine::TempFile::create(path);
    if (!tmp.ok()) return tmp.error();
    MOJO_RETURN_IF_ERROR(tmp->closeDescriptor());  // LibTorch writes it by name
    archive.save_to(tmp->path());
    MOJO_RETURN_IF_ERROR(tmp->commit());
  } catch (const std::exception& e) {
    return Error(path + ": cannot write the model file: " + oneLine(e));
  }
  auto json_path = std::filesystem::path(path).replace_extension(".json").string();
  auto pretty = nlohmann::json::parse(meta_json, nullptr, false);
  return engine::writeFileAtomic(
      json_path, pretty.is_discarded()
                     ? meta_json
                     : pretty.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

engine::Expected<std::string> readModelMeta(const std::string& path) {
  if (!std::filesystem::exists(path)) return Error(path + ": no such model file");
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    c10::IValue meta;
    if (!archive.try_read("meta", meta) || !meta.isString())
      return Error(path + ": not a MOJO model file (no metadata)");
    return meta.toStringRef();
  } catch (const std::exception& e) {
    return Error(path + ": not a readable MOJO model file: " + oneLine(e));
  }
}

engine::Status loadModelWeights(const std::string& path, const std::string& name,
                                torch::nn::Module* module, torch::optim::Optimizer* optimizer) {
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    torch::serialize::InputArchive m;
    if (!archive.try_read(name, m)) return Error(path + ": holds no weights named '" + name + "'");
    // LibTorch's load replaces each tensor with the stored one whatever its shape: compare the
    // shapes the options gave with what was loaded (metadata that disagrees with its weights).
    std::vector<std::pair<std::string, std::vector<std::int64_t>>> expected;
    for (const auto& p : module->named_parameters(true))
      expected.emplace_back(p.key(), p.value().sizes().vec());
    module->load(m);
    std::size_t i = 0;
    for (const auto& p : module->named_parameters(true)) {
      if (i >= expected.size() || p.value().sizes().vec() != expected[i].second) {
        auto text = [](const std::vector<std::int64_t>& v) {
          std::string t = "[";
          for (std::size_t k = 0; k < v.size(); ++k) t += (k ? ", " : "") + std::to_string(v[k]);
          return t + "]";
        };
        return Error(path + ": weights '" + name + "." + p.key() + "' are " +
                     text(p.value().sizes().vec()) + ", the model's metadata makes them " +
                     (i < expected.size() ? text(expected[i].second) : "absent") +
                     " (metadata and weights disagree)");
      }
      ++i;
    }
    if (optimizer) {
      torch::serialize::InputArchive o;
      if (archive.try_read("optimizer", o)) optimizer->load(o);
    }
  } catch (const std::exception& e) {
    return Error(path + ": the weights do not fit the model: " + oneLine(e));
  }
  return engine::Status::Ok();
}

}  // namespace mojo::model
