#include "image_io.h"

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "quiet_stderr.h"
#include "svolod/baker/memory_budget.h"
#include "svolod/format/atomic_file.h"
#include "svolod/format/error.h"
#include "svolod/runtime/image_error.h"

namespace svolod::tools {

namespace {

void WriteAtomically(const std::filesystem::path& path, const runtime::Image& image,
                     OIIO::TypeDesc type, const void* pixels) {
  // The temporary keeps the extension: OpenImageIO picks the format by it.
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  const std::filesystem::path tmp = dir / ("." + path.stem().string() + ".tmp" +
                                           std::to_string(getpid()) + path.extension().string());
  auto out = OIIO::ImageOutput::create(path.string());
  if (!out) throw format::IoError(path.string() + ": no image writer for this extension");
  struct Tracked {  // removed on SIGINT and SIGTERM while being written
    int slot;
    ~Tracked() { format::UntrackTemporary(slot); }
  } tracked{format::TrackTemporary(tmp)};
  const OIIO::ImageSpec spec(image.width, image.height, 3, type);
  if (!out->open(tmp.string(), spec) || !out->write_image(type, pixels) || !out->close()) {
    const std::string why = out->geterror();
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw format::IoError(path.string() + ": cannot write image" +
                          (why.empty() ? "" : ": " + format::OneLine(why)));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw format::IoError(path.string() + ": cannot rename the temporary image into place");
  }
}

}  // namespace

bool HasImageWriter(const std::filesystem::path& path) {
  return path.has_extension() && OIIO::ImageOutput::create(path.string()) != nullptr;
}

runtime::Image ReadLinearImage(const std::filesystem::path& path) {
  const QuietStderr quiet;  // libpng prints its errors too; OpenImageIO's message says it
  auto in = OIIO::ImageInput::open(path.string());
  if (!in)
    throw format::IoError(path.string() +
                          ": cannot read image: " + format::OneLine(OIIO::geterror()));
  const OIIO::ImageSpec& spec = in->spec();
  runtime::Image image;
  image.width = spec.width;
  image.height = spec.height;
  const int channels = spec.nchannels;
  if (channels < 1 || spec.width <= 0 || spec.height <= 0)
    throw format::IoError(path.string() + ": the image has no pixels");
  // The header's size, checked before it is allocated (a 200-byte PNG may declare 60000^2).
  const double bytes = 4.0 * spec.width * spec.height * (channels + 3);
  if (bytes > static_cast<double>(baker::AvailableMemoryBytes()))
    throw format::IoError(path.string() + ": a " + std::to_string(spec.width) + "x" +
                          std::to_string(spec.height) + " image needs " +
                          baker::FormatBytes(static_cast<std::uint64_t>(bytes)) +
                          ", more than this process may use");
  std::vector<float> pixels(static_cast<std::size_t>(spec.width) * spec.height * channels);
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, pixels.data()))
    throw format::IoError(path.string() +
                          ": cannot read image: " + format::OneLine(in->geterror()));
  // 8- and 16-bit files are display-referred: undo the sRGB curve so both sides compare linear.
  const bool encoded = spec.format.basetype == OIIO::TypeDesc::UINT8 ||
                       spec.format.basetype == OIIO::TypeDesc::UINT16;
  image.rgb.resize(static_cast<std::size_t>(spec.width) * spec.height * 3);
  for (std::size_t p = 0; p < static_cast<std::size_t>(spec.width) * spec.height; ++p)
    for (int c = 0; c < 3; ++c) {
      float v = pixels[p * static_cast<std::size_t>(channels) +
                       static_cast<std::size_t>(std::min(c, channels - 1))];
      if (encoded) v = v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
      image.rgb[p * 3 + static_cast<std::size_t>(c)] = v;
    }
  return image;
}

void WriteLinearImage(const std::filesystem::path& path, const runtime::Image& image) {
  WriteAtomically(path, image, OIIO::TypeDesc::FLOAT, image.rgb.data());
}

void WriteSrgbImage(const std::filesystem::path& path, const runtime::Image& image) {
  std::vector<std::uint8_t> bytes(image.rgb.size());
  for (std::size_t i = 0; i < bytes.size(); ++i)
    bytes[i] = static_cast<std::uint8_t>(std::lround(runtime::LinearToSrgb(image.rgb[i]) * 255));
  WriteAtomically(path, image, OIIO::TypeDesc::UINT8, bytes.data());
}

}  // namespace svolod::tools
