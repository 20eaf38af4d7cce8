// libFuzzer target: ASF and AMC parsing. The first line break splits the input: the part before a
// "\n===\n" separator is the ASF, the rest the AMC (a fixed valid ASF when there is no separator).
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/motion/asf_amc_reader.h"

namespace {
const char kAsf[] =
    ":units\n length 0.45\n angle deg\n:root\n order TX TY TZ RX RY RZ\n axis XYZ\n position 0 0 "
    "0\n"
    " orientation 0 0 0\n:bonedata\n begin\n name a\n direction 0 1 0\n length 3\n axis 0 0 0 XYZ\n"
    " dof rx ry rz\n end\n begin\n name b\n direction 1 0 0\n length 2\n axis 0 0 90 XYZ\n dof "
    "rx\n end\n"
    ":hierarchy\n begin\n root a\n a b\n end\n";
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  std::string asf_text = kAsf, amc_text = text;
  std::size_t sep = text.find("\n===\n");
  if (sep != std::string::npos) {
    asf_text = text.substr(0, sep);
    amc_text = text.substr(sep + 5);
  }
  mojo::engine::MotionReadOptions options;
  options.max_frames = 100000;
  auto asf = mojo::engine::parseAsf(asf_text, "fuzz.asf", options);
  if (asf.ok()) (void)mojo::engine::parseAmc(amc_text, "fuzz.amc", *asf, options);
  return 0;
}
