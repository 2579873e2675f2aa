// Reading and writing rendered images through OpenImageIO; writes are atomic (temporary file,
// then rename).
#pragma once

#include <filesystem>

#include "svolod/runtime/path_tracer.h"

namespace svolod::tools {

// Linear float RGB, in any format OpenImageIO writes (EXR keeps it linear). Throws
// format::IoError naming the path.
void WriteLinearImage(const std::filesystem::path& path, const runtime::Image& image);
// Whether OpenImageIO has a writer for the path's extension (checked before a render).
bool HasImageWriter(const std::filesystem::path& path);
// sRGB-encoded 8-bit (PNG, JPEG ...), clamped.
void WriteSrgbImage(const std::filesystem::path& path, const runtime::Image& image);

// The first three channels as linear float RGB (8-bit files are sRGB-decoded by OpenImageIO's
// colour conversion when tagged so; EXR and HDR are linear). Throws format::IoError naming the
// path.
runtime::Image ReadLinearImage(const std::filesystem::path& path);

}  // namespace svolod::tools
