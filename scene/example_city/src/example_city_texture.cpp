// The monument's displacement map: tileable fractal value noise (Perlin 1985's lattice noise
// with values instead of gradients), written as a 16-bit single-channel PNG through OpenImageIO
// into memory, so the generator compares bytes before it writes anything.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "example_city_internal.h"
#include "svolod/format/error.h"

namespace svolod::example_city::detail {
namespace {

// The lattice value at (x, y) of an octave with `period` cells per tile, wrapped so that the
// noise tiles (the texture lookup wraps periodically).
double LatticeValue(std::uint64_t seed, int octave, int period, int x, int y) {
  x = ((x % period) + period) % period;
  y = ((y % period) + period) % period;
  Rng rng(HashSeed(seed, static_cast<std::uint64_t>(octave), static_cast<std::uint64_t>(x),
                   static_cast<std::uint64_t>(y)));
  return rng.Uniform();
}

double ValueNoise(std::uint64_t seed, int octave, int period, double u, double v) {
  const double x = u * period, y = v * period;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const auto smooth = [](double t) { return t * t * t * (t * (6 * t - 15) + 10); };
  const double tx = smooth(x - x0), ty = smooth(y - y0);
  const double a = LatticeValue(seed, octave, period, x0, y0);
  const double b = LatticeValue(seed, octave, period, x0 + 1, y0);
  const double c = LatticeValue(seed, octave, period, x0, y0 + 1);
  const double d = LatticeValue(seed, octave, period, x0 + 1, y0 + 1);
  return (a + tx * (b - a)) + ty * ((c + tx * (d - c)) - (a + tx * (b - a)));
}

}  // namespace

std::vector<std::byte> MakeHeightMapPng(std::uint64_t seed, int size) {
  // Octaves of doubling frequency and halving amplitude (fBm); the lowest one ridged, as
  // weathered rock has creases rather than bumps.
  std::vector<double> height(static_cast<std::size_t>(size) * size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double u = (x + 0.5) / size, v = (y + 0.5) / size;
      double sum = 0, amplitude = 1;
      for (int octave = 0; octave < 6; ++octave, amplitude *= 0.5) {
        double value = ValueNoise(seed, octave, 4 << octave, u, v);
        if (octave == 0) value = 1 - std::abs(2 * value - 1);
        sum += amplitude * value;
      }
      height[static_cast<std::size_t>(y) * size + x] = sum;
    }
  const auto [lo, hi] = std::minmax_element(height.begin(), height.end());
  const double low = *lo, range = std::max(*hi - *lo, 1e-9);
  std::vector<std::uint16_t> pixels(height.size());
  for (std::size_t i = 0; i < height.size(); ++i)
    pixels[i] = static_cast<std::uint16_t>(std::lround(65535 * (height[i] - low) / range));

  OIIO::Filesystem::IOVecOutput memory;
  auto out = OIIO::ImageOutput::create("height.png", &memory);
  const OIIO::ImageSpec spec(size, size, 1, OIIO::TypeDesc::UINT16);
  if (!out || !out->open("height.png", spec) ||
      !out->write_image(OIIO::TypeDesc::UINT16, pixels.data()) || !out->close())
    throw format::IoError("height map: " +
                          format::OneLine(out ? out->geterror() : OIIO::geterror()));
  const std::vector<unsigned char>& bytes = memory.buffer();
  std::vector<std::byte> result(bytes.size());
  std::memcpy(result.data(), bytes.data(), bytes.size());
  return result;
}

}  // namespace svolod::example_city::detail
