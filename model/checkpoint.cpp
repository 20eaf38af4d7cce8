#include "model/checkpoint.h"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "engine/io/file_io.h"
#include "engine/io/temp_file.h"

namespace mojo::model {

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
    return Error(path + ": cannot write the model file: " + e.what());
  }
  auto json_path = std::filesystem::path(path).replace_extension(".json").string();
  auto pretty = nlohmann::json::parse(meta_json, nullptr, false);
  return engine::writeFileAtomic(json_path,
                                 pretty.is_discarded() ? meta_json : pretty.dump(1) + "\n");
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
    return Error(path +
                 ": not a readable MOJO model file: " + std::string(e.what()).substr(0, 200));
  }
}

engine::Status loadModelWeights(const std::string& path, const std::string& name,
                                torch::nn::Module* module, torch::optim::Optimizer* optimizer) {
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    torch::serialize::InputArchive m;
    if (!archive.try_read(name, m)) return Error(path + ": holds no weights named '" + name + "'");
    module->load(m);
    if (optimizer) {
      torch::serialize::InputArchive o;
      if (archive.try_read("optimizer", o)) optimizer->load(o);
    }
  } catch (const std::exception& e) {
    return Error(path +
                 ": the weights do not fit the model: " + std::string(e.what()).substr(0, 300));
  }
  return engine::Status::Ok();
}

}  // namespace mojo::model
