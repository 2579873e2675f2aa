// The image error an LOD costs, as the paper's Table 2 measures it: RMSE of display values
// (sRGB-encoded, clamped to [0, 1]) against a reference render, with the linear RMSE, PSNR and
// the largest difference beside it. `svolod compare`, the render benchmarks and the evaluation
// suite all report this one measure.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "svolod/runtime/path_tracer.h"

namespace svolod::runtime {

struct ImageError {
  double rmse_srgb = 0, rmse_linear = 0, psnr_db = 0, max_abs_srgb = 0;
  // Mean of (test - reference)^2 / (reference^2 + 0.01), linear: an error relative to the
  // brightness, which weighs dark regions as much as bright ones.
  double rel_mse = 0;
  std::size_t pixels = 0;  // compared (all, or those of the mask)
};

// test against reference, pixel by pixel. A NaN value makes rmse_srgb and psnr_db NaN;
// non-finite linear differences count as 0 in rmse_linear. Throws std::invalid_argument when the
// sizes differ.
// With a mask (one byte per pixel), only the pixels where it is non-zero count: the error over
// an object's own pixels, which a whole image of background dilutes.
ImageError CompareImages(const Image& test, const Image& reference,
                         std::span<const std::uint8_t> mask = {});

// The sRGB transfer function (IEC 61966-2-1) of a value clamped to [0, 1].
float LinearToSrgb(float c);

}  // namespace svolod::runtime
