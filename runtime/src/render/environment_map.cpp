#include "svolod/runtime/environment_map.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <system_error>

#include "svolod/format/error.h"

namespace svolod::runtime {

namespace {

constexpr double kPiD = 3.14159265358979323846;

// pbrt-v4's PiecewiseConstant1D over [0, 1] (PBR 4th ed. Section A.4), as plain arrays: n
// values of a non-negative function, the CDF of the step function they define (n + 1 entries,
// cdf[0] = 0, cdf[n] = 1) and its integral. The CDF is accumulated in double, so that a row of
// thousands of texels does not lose the small ones, and stored in float.
struct PiecewiseConstant1D {
  std::vector<float> func, cdf;
  double func_int = 0;

  explicit PiecewiseConstant1D(std::vector<float> f) : func(std::move(f)), cdf(func.size() + 1) {
    const std::size_t n = func.size();
    std::vector<double> c(n + 1, 0.0);
    for (std::size_t i = 1; i <= n; ++i)
      c[i] = c[i - 1] + static_cast<double>(func[i - 1]) / static_cast<double>(n);
    func_int = c[n];
    for (std::size_t i = 0; i <= n; ++i)
      cdf[i] = func_int > 0 ? static_cast<float>(c[i] / func_int)
                            : static_cast<float>(static_cast<double>(i) / static_cast<double>(n));
    cdf[n] = 1;
  }

  std::size_t size() const { return func.size(); }

  // Inverts the CDF: x in [0, 1) with density func[o] / func_int on its interval o. The largest
  // o with cdf[o] <= u skips intervals of zero width, so a zero-valued interval is never chosen.
  float Sample(float u, float* pdf, std::size_t* offset) const {
    const auto it = std::upper_bound(cdf.begin(), cdf.end(), u);
    const std::size_t o =
        std::min(size() - 1, static_cast<std::size_t>(std::max<std::ptrdiff_t>(
                                 0, static_cast<std::ptrdiff_t>(it - cdf.begin()) - 1)));
    float du = u - cdf[o];
    if (cdf[o + 1] - cdf[o] > 0) du /= cdf[o + 1] - cdf[o];
    *pdf = func_int > 0 ? static_cast<float>(func[o] / func_int) : 0.0f;
    *offset = o;
    return std::min((static_cast<float>(o) + du) / static_cast<float>(size()), 0x1.fffffep-1f);
  }
};

// A texel of a width x height map addressed periodically in x and clamped in y: the addressing
// of Lookup's bilinear interpolation.
std::size_t Texel(int x, int y, int width, int height) {
  x %= width;
  if (x < 0) x += width;
  y = std::clamp(y, 0, height - 1);
  return static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
         static_cast<std::size_t>(x);
}

}  // namespace

struct EnvironmentMap::Impl {
  int width = 0, height = 0;
  std::vector<float> rgb;
  // The 2D distribution (pbrt-v4's PiecewiseConstant2D, PBR 4th ed. Section A.5): one
  // conditional distribution over u per row and the marginal over the rows of their integrals.
  std::vector<PiecewiseConstant1D> conditional;
  std::vector<PiecewiseConstant1D> marginal;  // one element (a vector: no default constructor)
  bool black = true;

  Vec3f At(int x, int y) const {
    const float* t = &rgb[3 * Texel(x, y, width, height)];
    return {t[0], t[1], t[2]};
  }

  void BuildDistribution() {
    // The sampled function of a texel is the average over its area of the bilinearly
    // interpolated luminance: in each axis the interpolant between the texel's centre and its
    // neighbours' averages to (1/8, 3/4, 1/8) over the texel. Unlike the texel's own value
    // (pbrt-v4 pairs its sampler with a nearest-texel lookup), this is positive wherever the
    // bilinear Lookup is, so light sampling covers all of the map's radiance.
    const auto w = static_cast<std::size_t>(width);
    std::vector<float> lum(rgb.size() / 3), across(lum.size());
    for (std::size_t i = 0; i < lum.size(); ++i)
      lum[i] = Luminance({rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]});
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        across[Texel(x, y, width, height)] = 0.125f * lum[Texel(x - 1, y, width, height)] +
                                             0.75f * lum[Texel(x, y, width, height)] +
                                             0.125f * lum[Texel(x + 1, y, width, height)];
    std::vector<float> row_integrals;
    conditional.clear();
    conditional.reserve(static_cast<std::size_t>(height));
    for (int y = 0; y < height; ++y) {
      // sin theta at the row's centre: the solid angle a texel of the row covers, relative.
      const auto sin_theta = static_cast<float>(
          std::sin(kPiD * (static_cast<double>(y) + 0.5) / static_cast<double>(height)));
      std::vector<float> f(w);
      for (int x = 0; x < width; ++x)
        f[static_cast<std::size_t>(x)] =
            sin_theta * (0.125f * across[Texel(x, y - 1, width, height)] +
                         0.75f * across[Texel(x, y, width, height)] +
                         0.125f * across[Texel(x, y + 1, width, height)]);
      conditional.emplace_back(std::move(f));
      row_integrals.push_back(static_cast<float>(conditional.back().func_int));
    }
    marginal.clear();
    marginal.emplace_back(std::move(row_integrals));
    black = !(marginal[0].func_int > 0);
  }
};

namespace {

[[noreturn]] void Fail(const std::string& name, const std::string& why) {
  throw std::runtime_error(name + ": " + why);
}

}  // namespace

EnvironmentMap::EnvironmentMap(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
EnvironmentMap::~EnvironmentMap() = default;

namespace {

// Checks the texels (name: the file, for the messages) and clamps negative ones to 0.
void Validate(const std::string& name, int width, int height, std::vector<float>& rgb) {
  if (width <= 0 || height <= 0)
    Fail(name, "the environment map has no pixels (" + std::to_string(width) + " x " +
                   std::to_string(height) + ")");
  if (rgb.size() != 3 * static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
    Fail(name, "the environment map needs " + std::to_string(width) + " x " +
                   std::to_string(height) + " x 3 floats, got " + std::to_string(rgb.size()));
  for (std::size_t i = 0; i < rgb.size(); ++i) {
    if (!std::isfinite(rgb[i])) {
      const std::size_t texel = i / 3, w = static_cast<std::size_t>(width);
      Fail(name, "the environment map's texel (" + std::to_string(texel % w) + ", " +
                     std::to_string(texel / w) + ") is not finite (NaN or infinity)");
    }
    rgb[i] = std::max(rgb[i], 0.0f);  // negative radiance is no light; clamp it
  }
}

}  // namespace

std::shared_ptr<const EnvironmentMap> EnvironmentMap::FromPixels(int width, int height,
                                                                 std::vector<float> rgb) {
  Validate("environment map in memory", width, height, rgb);
  auto impl = std::make_unique<Impl>();
  impl->width = width;
  impl->height = height;
  impl->rgb = std::move(rgb);
  impl->BuildDistribution();
  return std::shared_ptr<const EnvironmentMap>(new EnvironmentMap(std::move(impl)));
}

std::shared_ptr<const EnvironmentMap> EnvironmentMap::Load(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    Fail(name, "cannot read the environment map: no such file");
  OIIO::ImageBuf image(name);
  // Float pixels whatever the file stores; OpenImageIO scales integer formats to [0, 1].
  if (!image.read(0, 0, /*force=*/true, OIIO::TypeDesc::FLOAT))
    Fail(name, "cannot read the environment map: " + format::OneLine(image.geterror()));
  const OIIO::ImageSpec spec = image.spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
    Fail(name, "the environment map has no pixels");
  // Integer files (PNG, 8-bit TIFF) usually hold sRGB-encoded values; the renderer wants
  // linear radiance. OpenImageIO knows the file's colour space and converts.
  if (OIIO::Strutil::iequals(spec.get_string_attribute("oiio:ColorSpace"), "sRGB")) {
    OIIO::ImageBuf linear = OIIO::ImageBufAlgo::colorconvert(image, "sRGB", "linear");
    if (linear.has_error())
      Fail(name,
           "cannot convert the environment map from sRGB: " + format::OneLine(linear.geterror()));
    image = std::move(linear);
  }
  const int channels = spec.nchannels;
  std::vector<float> all(static_cast<std::size_t>(spec.width) *
                         static_cast<std::size_t>(spec.height) *
                         static_cast<std::size_t>(channels));
  if (!image.get_pixels(image.roi(), OIIO::TypeDesc::FLOAT, all.data()))
    Fail(name, "cannot read the environment map's pixels: " + format::OneLine(image.geterror()));
  // One or two channels (grey, grey + alpha): grey; three or more: RGB, the rest ignored.
  const std::size_t texels = all.size() / static_cast<std::size_t>(channels);
  std::vector<float> rgb(3 * texels);
  for (std::size_t i = 0; i < texels; ++i)
    for (std::size_t c = 0; c < 3; ++c)
      rgb[3 * i + c] = all[i * static_cast<std::size_t>(channels) + (channels >= 3 ? c : 0)];
  Validate(name, spec.width, spec.height, rgb);  // here, for messages that name the file
  return FromPixels(spec.width, spec.height, std::move(rgb));
}

Vec2f EnvironmentMap::DirectionToUv(Vec3f d) {
  const float u = 0.5f + std::atan2(d.x, -d.z) / (2 * kPi);
  const float v = std::acos(std::clamp(d.y, -1.0f, 1.0f)) / kPi;
  return {std::clamp(u, 0.0f, 1.0f), std::clamp(v, 0.0f, 1.0f)};
}

Vec3f EnvironmentMap::UvToDirection(Vec2f uv) {
  const float theta = kPi * uv.y, phi = 2 * kPi * (uv.x - 0.5f);
  const float sin_theta = std::sin(theta);
  return {sin_theta * std::sin(phi), std::cos(theta), -sin_theta * std::cos(phi)};
}

Vec3f EnvironmentMap::Lookup(Vec3f direction) const {
  const Vec2f uv = DirectionToUv(direction);
  // Texel centres sit at half-integer coordinates.
  const float x = uv.x * static_cast<float>(impl_->width) - 0.5f;
  const float y = uv.y * static_cast<float>(impl_->height) - 0.5f;
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  const float dx = x - fx0, dy = y - fy0;
  const int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0);
  return (impl_->At(x0, y0) * (1 - dx) + impl_->At(x0 + 1, y0) * dx) * (1 - dy) +
         (impl_->At(x0, y0 + 1) * (1 - dx) + impl_->At(x0 + 1, y0 + 1) * dx) * dy;
}

EnvironmentSample EnvironmentMap::Sample(Vec2f u) const {
  EnvironmentSample s;
  if (impl_->black) return s;
  // PiecewiseConstant2D::Sample: the row from the marginal, then u within the row.
  float pdf_v = 0, pdf_u = 0;
  std::size_t row = 0, column = 0;
  const float v = impl_->marginal[0].Sample(u.y, &pdf_v, &row);
  const float uu = impl_->conditional[row].Sample(u.x, &pdf_u, &column);
  s.direction = UvToDirection({uu, v});
  // sin theta from the direction, as Pdf computes it, so that both agree.
  const float sin_theta = std::sqrt(s.direction.x * s.direction.x + s.direction.z * s.direction.z);
  if (!(sin_theta > 0)) return EnvironmentSample{};
  s.pdf = pdf_u * pdf_v / (2 * kPi * kPi * sin_theta);
  return s;
}

float EnvironmentMap::Pdf(Vec3f direction) const {
  if (impl_->black) return 0;
  const float sin_theta = std::sqrt(direction.x * direction.x + direction.z * direction.z);
  if (!(sin_theta > 0)) return 0;
  const Vec2f uv = DirectionToUv(direction);
  const auto column = std::min(static_cast<std::size_t>(impl_->width) - 1,
                               static_cast<std::size_t>(uv.x * static_cast<float>(impl_->width)));
  const auto row = std::min(static_cast<std::size_t>(impl_->height) - 1,
                            static_cast<std::size_t>(uv.y * static_cast<float>(impl_->height)));
  // p(u, v) = f(u, v) / integral of f, the 2D function's value over the marginal's integral.
  const float pdf_uv =
      static_cast<float>(impl_->conditional[row].func[column] / impl_->marginal[0].func_int);
  return pdf_uv / (2 * kPi * kPi * sin_theta);
}

bool EnvironmentMap::LooksBlack() const {
  return impl_->black;
}
int EnvironmentMap::width() const {
  return impl_->width;
}
int EnvironmentMap::height() const {
  return impl_->height;
}

}  // namespace svolod::runtime
