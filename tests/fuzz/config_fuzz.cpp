// libFuzzer target: the JSON the model library reads: training configs, CVAE and DLow options,
// and a model file's metadata.
#include <cstddef>
#include <cstdint>
#include <string>

#include "model/model_meta.h"
#include "model/training.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto c = mojo::model::TrainConfig::fromJson(text, "fuzz.json");
  if (c.ok()) {
    (void)c->validate();
    (void)c->toJson();
  }
  (void)mojo::model::CvaeOptions::fromJson(text);
  (void)mojo::model::DlowOptions::fromJson(text);
  (void)mojo::model::parseModelMeta(text, "fuzz.pt");
  return 0;
}
