#include "app/render/image_file.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "engine/io/temp_file.h"

namespace mojo::app {

engine::Status writeImage(const std::string& path, const RgbaImage& image) {
  if (image.width < 1 || image.height < 1 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height * 4)
    return engine::Error(path + ": the image to write is empty or malformed");
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path() && !fs::exists(target.parent_path(), ec))
    return engine::Error(path + ": the folder " + target.parent_path().string() +
                         " does not exist");
  // The temporary file keeps the extension (OpenImageIO picks the format by it); created
  // exclusively, removed on failure and on SIGINT/SIGTERM (engine/io/temp_file.h).
  auto out = OIIO::ImageOutput::create(path);
  if (!out) return engine::Error(path + ": no image writer for this extension (use .png)");
  MOJO_ASSIGN_OR_RETURN(auto tmp, engine::TempFile::create(path));
  MOJO_RETURN_IF_ERROR(tmp.closeDescriptor());  // OpenImageIO opens it by name
  OIIO::ImageSpec spec(image.width, image.height, 4, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:UnassociatedAlpha", 1);  // straight alpha, written as is
  if (!out->open(tmp.path(), spec))
    return engine::Error(path + ": cannot write (" + out->geterror() + ")");
  const bool ok = out->write_image(OIIO::TypeDesc::UINT8, image.pixels.data());
  const std::string err = ok ? "" : out->geterror();
  out->close();
  if (!ok) return engine::Error(path + ": writing failed (" + err + ")");
  MOJO_RETURN_IF_ERROR(tmp.commit());
  return engine::Status();
}

engine::Expected<RgbaImage> readImage(const std::string& path) {
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);  // keep straight alpha (no premultiplication)
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) return engine::Error(path + ": cannot read the image (" + OIIO::geterror() + ")");
  const OIIO::ImageSpec& spec = in->spec();
  RgbaImage img;
  img.width = spec.width, img.height = spec.height;
  const int ch = spec.nchannels;
  std::vector<std::uint8_t> raw(static_cast<std::size_t>(img.width) * img.height * ch);
  if (!in->read_image(0, 0, 0, ch, OIIO::TypeDesc::UINT8, raw.data()))
    return engine::Error(path + ": " + in->geterror());
  img.pixels.assign(static_cast<std::size_t>(img.width) * img.height * 4, 255);
  for (std::size_t p = 0; p < static_cast<std::size_t>(img.width) * img.height; ++p) {
    for (int c = 0; c < 4; ++c) {
      if (c < ch)
        img.pixels[4 * p + c] = raw[p * ch + c];
      else if (c < 3)
        img.pixels[4 * p + c] = raw[p * ch];  // grey
    }
  }
  return img;
}

engine::Expected<ImageDifference> compareImages(const RgbaImage& a, const RgbaImage& b,
                                                int threshold) {
  if (a.width != b.width || a.height != b.height)
    return engine::Error("image sizes differ: " + std::to_string(a.width) + "x" +
                         std::to_string(a.height) + " vs " + std::to_string(b.width) + "x" +
                         std::to_string(b.height));
  ImageDifference d;
  d.diff.width = a.width, d.diff.height = a.height;
  d.diff.pixels.assign(a.pixels.size(), 255);
  const std::size_t n = static_cast<std::size_t>(a.width) * a.height;
  double sum = 0;
  std::size_t over = 0;
  for (std::size_t p = 0; p < n; ++p) {
    int worst = 0;
    for (int c = 0; c < 4; ++c) {
      const int e = std::abs(int(a.pixels[4 * p + c]) - int(b.pixels[4 * p + c]));
      sum += e;
      worst = std::max(worst, e);
      if (c < 3) d.diff.pixels[4 * p + c] = static_cast<std::uint8_t>(std::min(255, 4 * e));
    }
    d.max_abs = std::max(d.max_abs, worst);
    over += worst > threshold;
  }
  d.mean_abs = n ? sum / (4.0 * n) : 0;
  d.fraction_over = n ? double(over) / n : 0;
  return d;
}

}  // namespace mojo::app
