#include "texture_lookup.h"

#include <OpenImageIO/texture.h>

#include <cmath>
#include <unordered_map>
#include <vector>

namespace svolod::runtime {

namespace {

// The sRGB decoding curve, as the baker's TextureCache applies it.
float SrgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

}  // namespace

struct TextureLookup::Impl {
  OIIO::TextureSystem* system = nullptr;  // created on the first Register
  struct File {
    OIIO::TextureSystem::TextureHandle* handle = nullptr;
    bool integer = false;    // integer pixel format: sRGB encoded
    int alpha_channel = -1;  // the spec's, -1 without one
  };
  std::vector<File> files;
  std::unordered_map<std::string, int> ids;
};

TextureLookup::TextureLookup() : impl_(std::make_unique<Impl>()) {}

TextureLookup::~TextureLookup() {
  if (impl_->system) OIIO::TextureSystem::destroy(impl_->system);
}

int TextureLookup::Register(const std::string& path) {
  if (path.empty()) return -1;
  if (auto it = impl_->ids.find(path); it != impl_->ids.end()) return it->second;
  if (!impl_->system) {
    impl_->system = OIIO::TextureSystem::create(/*shared=*/false);
    impl_->system->attribute("max_memory_MB", 1024.0f);
    impl_->system->attribute("autotile", 64);
    impl_->system->attribute("automip", 1);
  }
  int id = -1;
  const OIIO::ustring name(path);
  const OIIO::ImageSpec* spec = impl_->system->imagespec(name);
  OIIO::TextureSystem::TextureHandle* handle =
      spec ? impl_->system->get_texture_handle(name) : nullptr;
  if (handle && impl_->system->good(handle)) {
    id = static_cast<int>(impl_->files.size());
    impl_->files.push_back({handle, !spec->format.is_floating_point(), spec->alpha_channel});
  } else {
    (void)impl_->system->geterror();  // unreadable: fall back to the constant, drop the message
  }
  impl_->ids.emplace(path, id);
  return id;
}

bool TextureLookup::Lookup(int id, float u, float v, float width, int channels, float* out,
                           bool srgb_to_linear) const {
  if (id < 0 || static_cast<std::size_t>(id) >= impl_->files.size() || channels > 4) return false;
  const Impl::File& f = impl_->files[static_cast<std::size_t>(id)];
  OIIO::TextureOpt opt;
  opt.swrap = opt.twrap = OIIO::TextureOpt::WrapPeriodic;
  opt.fill = 0;
  float result[4];
  OIIO::TextureSystem::Perthread* thread = impl_->system->get_perthread_info();
  const float s = u, t = 1.0f - v;  // OIIO's t runs from the top of the image
  if (!impl_->system->texture(f.handle, thread, opt, s, t, width, 0, 0, width, channels, result)) {
    (void)impl_->system->geterror();
    return false;
  }
  if (srgb_to_linear && f.integer)
    for (int c = 0; c < channels && c < 3; ++c) result[c] = SrgbToLinear(result[c]);
  for (int c = 0; c < channels; ++c) out[c] = result[c];
  return true;
}

float TextureLookup::LookupAlpha(int id, float u, float v, float width,
                                 bool from_first_channel) const {
  if (id < 0 || static_cast<std::size_t>(id) >= impl_->files.size()) return 1;
  const Impl::File& f = impl_->files[static_cast<std::size_t>(id)];
  const int channel = f.alpha_channel >= 0 ? f.alpha_channel : (from_first_channel ? 0 : -1);
  if (channel < 0) return 1;
  OIIO::TextureOpt opt;
  opt.swrap = opt.twrap = OIIO::TextureOpt::WrapPeriodic;
  opt.firstchannel = channel;
  float alpha = 1;
  OIIO::TextureSystem::Perthread* thread = impl_->system->get_perthread_info();
  if (!impl_->system->texture(f.handle, thread, opt, u, 1.0f - v, width, 0, 0, width, 1, &alpha)) {
    (void)impl_->system->geterror();
    return 1;
  }
  return alpha;
}

}  // namespace svolod::runtime
