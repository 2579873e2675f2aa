#include "svolod/runtime/image_error.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace svolod::runtime {

float LinearToSrgb(float c) {
  c = std::clamp(c, 0.0f, 1.0f);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1 / 2.4f) - 0.055f;
}

ImageError CompareImages(const Image& test, const Image& reference,
                         std::span<const std::uint8_t> mask) {
  if (test.width != reference.width || test.height != reference.height ||
      test.rgb.size() != reference.rgb.size())
    throw std::invalid_argument(
        "CompareImages: " + std::to_string(test.width) + "x" + std::to_string(test.height) +
        " against " + std::to_string(reference.width) + "x" + std::to_string(reference.height));
  if (!mask.empty() && mask.size() * 3 != test.rgb.size())
    throw std::invalid_argument("CompareImages: the mask is not one byte per pixel");
  double sum_srgb = 0, sum_linear = 0, sum_relative = 0, max_abs = 0;
  std::size_t values = 0;
  for (std::size_t i = 0; i < test.rgb.size(); ++i) {
    if (!mask.empty() && !mask[i / 3]) continue;
    const double d = LinearToSrgb(test.rgb[i]) - LinearToSrgb(reference.rgb[i]);
    const double l = static_cast<double>(test.rgb[i]) - reference.rgb[i];
    const double r = reference.rgb[i];
    sum_srgb += d * d;
    sum_linear += std::isfinite(l) ? l * l : 0;
    sum_relative += std::isfinite(l) ? l * l / (r * r + 0.01) : 0;
    max_abs = std::max(max_abs, std::abs(d));
    ++values;
  }
  const double n = static_cast<double>(std::max<std::size_t>(values, 1));
  ImageError e;
  e.pixels = values / 3;
  e.rel_mse = sum_relative / n;
  e.rmse_srgb = std::sqrt(sum_srgb / n);
  e.rmse_linear = std::sqrt(sum_linear / n);
  // NaN (a NaN pixel) stays NaN: only a true zero is a perfect match.
  e.psnr_db = e.rmse_srgb > 0    ? 20 * std::log10(1 / e.rmse_srgb)
              : e.rmse_srgb == 0 ? INFINITY
                                 : NAN;
  e.max_abs_srgb = max_abs;
  return e;
}

}  // namespace svolod::runtime
