// libFuzzer target: .npz (zip + npy) and bare .npy parsing, then the AMASS reader on top.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/io/npy.h"
#include "engine/io/npz.h"
#include "engine/motion/amass_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  auto array = mojo::engine::parseNpy(bytes, "fuzz.npy");
  if (array.ok()) {
    (void)array->toDoubles();
    (void)array->toStrings();
  }
  auto npz = mojo::engine::NpzFile::parse(bytes, "fuzz.npz");
  if (npz.ok()) (void)mojo::engine::parseAmass(*npz);
  return 0;
}
