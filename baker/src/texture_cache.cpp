#include "svolod/baker/texture_cache.h"

#include <OpenImageIO/texture.h>

#include <cmath>
#include <mutex>
#include <unordered_map>

#include "svolod/baker/error.h"
#include "svolod/format/error.h"

namespace svolod::baker {

namespace {

float SrgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

}  // namespace

struct TextureCache::Impl {
  OIIO::TextureSystem* system = nullptr;
  std::mutex mutex;
  struct Format {
    bool integer = false;    // integer pixel format: sRGB encoded
    int alpha_channel = -1;  // the spec's, -1 without one
  };
  std::unordered_map<std::string, Format> formats;  // known-readable files

  Format Describe(const std::string& path) {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = formats.find(path);
    if (it != formats.end()) return it->second;
    const OIIO::ImageSpec* spec = system->imagespec(OIIO::ustring(path));
    if (!spec) {
      const std::string why = system->geterror();
      throw InputError(path + ": cannot read texture" +
                       (why.empty() ? "" : ": " + format::OneLine(why)));
    }
    const Format f{!spec->format.is_floating_point(), spec->alpha_channel};
    formats.emplace(path, f);
    return f;
  }
  bool IsInteger(const std::string& path) { return Describe(path).integer; }
};

TextureCache::TextureCache() : impl_(std::make_unique<Impl>()) {
  impl_->system = OIIO::TextureSystem::create(/*shared=*/false);
  // Bakes read many textures once; keep the cache moderate and never auto-convert to tiles on
  // disk.
  impl_->system->attribute("max_memory_MB", 1024.0f);
  impl_->system->attribute("autotile", 64);
  impl_->system->attribute("automip", 1);
}

TextureCache::~TextureCache() {
  OIIO::TextureSystem::destroy(impl_->system);
}

void TextureCache::Require(const std::string& path) {
  (void)impl_->IsInteger(path);
}

void TextureCache::Lookup(const std::string& path, float u, float v, float width, int channels,
                          float* out, bool srgb_to_linear) {
  const bool integer = impl_->IsInteger(path);
  OIIO::TextureOpt opt;
  opt.swrap = opt.twrap = OIIO::TextureOpt::WrapPeriodic;
  opt.fill = 0;
  const float s = u, t = 1.0f - v;  // OIIO's t runs from the top of the image
  if (!impl_->system->texture(OIIO::ustring(path), opt, s, t, width, 0, 0, width, channels, out)) {
    const std::string why = impl_->system->geterror();
    throw InputError(path + ": texture lookup failed" +
                     (why.empty() ? "" : ": " + format::OneLine(why)));
  }
  if (srgb_to_linear && integer)
    for (int c = 0; c < channels && c < 3; ++c) out[c] = SrgbToLinear(out[c]);
}

float TextureCache::LookupAlpha(const std::string& path, float u, float v, float width,
                                bool from_first_channel) {
  const Impl::Format f = impl_->Describe(path);
  const int channel = f.alpha_channel >= 0 ? f.alpha_channel : (from_first_channel ? 0 : -1);
  if (channel < 0) return 1;  // no alpha channel: opaque
  OIIO::TextureOpt opt;
  opt.swrap = opt.twrap = OIIO::TextureOpt::WrapPeriodic;
  opt.firstchannel = channel;
  float alpha = 1;
  if (!impl_->system->texture(OIIO::ustring(path), opt, u, 1.0f - v, width, 0, 0, width, 1,
                              &alpha)) {
    const std::string why = impl_->system->geterror();
    throw InputError(path + ": texture lookup failed" +
                     (why.empty() ? "" : ": " + format::OneLine(why)));
  }
  return alpha;
}

}  // namespace svolod::baker
