// Texture lookups for textured triangles at render time, through OpenImageIO's TextureSystem
// (an internal helper of RenderScene; the baker has its own TextureCache and runtime must not
// depend on it). Conventions match baker/src/texture_cache.cpp exactly: UVs are OBJ style (v up,
// (0, 0) the bottom-left of the image), wrapping is periodic, the filter width is a width in UV
// units (dsdx = dtdy = width), and integer-format (8/16-bit) files are sRGB encoded, so their
// first three channels are linearized; float files are taken as linear.
#pragma once

#include <memory>
#include <string>

namespace svolod::runtime {

class TextureLookup {
 public:
  TextureLookup();
  ~TextureLookup();
  TextureLookup(const TextureLookup&) = delete;
  TextureLookup& operator=(const TextureLookup&) = delete;

  // Registers a file (not thread safe: call while building the scene). Returns its id, or -1 when
  // the path is empty or the file cannot be read (lookups then keep the material's constant).
  int Register(const std::string& path);

  // Thread safe. Fills out[0, channels) and returns true, or returns false (out untouched) when
  // the id is invalid or the lookup fails.
  bool Lookup(int id, float u, float v, float width, int channels, float* out,
              bool srgb_to_linear) const;

  // Thread safe. Coverage at (u, v): the file's alpha channel, linear; a file without one gives
  // 1, or its first channel when `from_first_channel`. 1 when the id is invalid or the lookup
  // fails.
  float LookupAlpha(int id, float u, float v, float width, bool from_first_channel) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svolod::runtime
