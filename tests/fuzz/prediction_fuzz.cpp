// libFuzzer target: the npz files the programs read beyond clips: a prediction's fitted bodies
// (engine/export/prediction_file.h), a `mojo prepare` dataset (engine/motion/motion_dataset.h)
// and a take (engine/export/take_file.h, then its metrics: engine/metrics/take_metrics.h).
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/export/prediction_file.h"
#include "engine/export/take_file.h"
#include "engine/io/npz.h"
#include "engine/metrics/take_metrics.h"
#include "engine/motion/motion_dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  auto npz = mojo::engine::NpzFile::parse(bytes, "fuzz.npz");
  if (!npz.ok()) return 0;
  auto bodies = mojo::engine::predictionBodiesFromNpz(*npz, "fuzz.npz", 16);
  if (bodies.ok()) (void)bodies->motion();
  (void)mojo::engine::motionDatasetFromNpz(*npz, "fuzz.npz");
  auto take = mojo::engine::takeFromNpz(*npz, "fuzz.npz");
  if (take.ok()) (void)mojo::engine::takeStats(*take);
  return 0;
}
