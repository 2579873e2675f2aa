// Filtered texture lookups for baking, through OpenImageIO's TextureSystem (MIP-mapped, cached,
// thread-safe). UVs follow the OBJ convention: (0, 0) is the image's bottom-left corner.
#pragma once

#include <memory>
#include <string>

namespace svolod::baker {

class TextureCache {
 public:
  TextureCache();
  ~TextureCache();
  TextureCache(const TextureCache&) = delete;
  TextureCache& operator=(const TextureCache&) = delete;

  // Throws InputError naming the file when it cannot be read as an image.
  void Require(const std::string& path);

  // Filtered lookup of `channels` values (1 to 4) at (u, v), wrapping periodically, over an
  // isotropic footprint `width` in UV units (0: the finest MIP level). Integer-valued images
  // (8/16-bit, in practice sRGB-encoded colour) are linearized when `srgb_to_linear` is set.
  void Lookup(const std::string& path, float u, float v, float width, int channels, float* out,
              bool srgb_to_linear = false);

  // Coverage at (u, v) (MaterialTextures::alpha): the image's alpha channel, linear; an image
  // without one gives 1, or its first channel when `from_first_channel`.
  float LookupAlpha(const std::string& path, float u, float v, float width,
                    bool from_first_channel);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svolod::baker
