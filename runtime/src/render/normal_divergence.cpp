#include "svolod/runtime/normal_divergence.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pcg32.h"
#include "svolod/format/codecs.h"

namespace svolod::runtime {

int NormalHistogram::CellOf(Vec3f d) {
  // The octahedral coordinates, cut into kSide bins each.
  const Vec2f uv = format::OctahedralProjection(d);
  const auto bin = [](float x) {
    return std::clamp(static_cast<int>((x + 1.0f) * 0.5f * kSide), 0, kSide - 1);
  };
  return bin(uv.y) * kSide + bin(uv.x);
}

void NormalHistogram::Add(Vec3f direction) {
  ++counts[static_cast<std::size_t>(CellOf(direction))];
}

std::uint64_t NormalHistogram::total() const {
  std::uint64_t n = 0;
  for (const std::uint32_t c : counts) n += c;
  return n;
}

double JensenShannonDivergence(std::span<const std::uint32_t> p, std::span<const std::uint32_t> q) {
  if (p.size() != q.size())
    throw std::invalid_argument("JensenShannonDivergence: histograms of different sizes");
  double np = 0, nq = 0;
  for (std::size_t i = 0; i < p.size(); ++i) np += p[i], nq += q[i];
  if (np == 0 || nq == 0) return np == nq ? 0.0 : 1.0;
  // JSD = H(M) - (H(P) + H(Q)) / 2 with M = (P + Q) / 2, term by term in base 2.
  double jsd = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double a = p[i] / np, b = q[i] / nq, m = 0.5 * (a + b);
    if (a > 0) jsd += 0.5 * a * std::log2(a / m);
    if (b > 0) jsd += 0.5 * b * std::log2(b / m);
  }
  return std::clamp(jsd, 0.0, 1.0);
}

double JensenShannonDivergence(const NormalHistogram& p, const NormalHistogram& q) {
  return JensenShannonDivergence(std::span<const std::uint32_t>(p.counts),
                                 std::span<const std::uint32_t>(q.counts));
}

namespace {

// One pixel's rays into `scene`: the normals its hits show, misses apart.
NormalHistogram PixelHistogram(const RenderScene& scene, const PinholeRays& pinhole, int px, int py,
                               int rays, std::uint64_t seed) {
  Pcg32 rng(seed, static_cast<std::uint64_t>(py) * static_cast<std::uint64_t>(pinhole.width) +
                      static_cast<std::uint64_t>(px));
  NormalHistogram h;
  for (int i = 0; i < rays; ++i) {
    const Vec2f jitter = rng.Uniform2();
    const Vec3f u = {rng.Uniform(), rng.Uniform(), rng.Uniform()};
    const auto hit = scene.Intersect(
        pinhole.Through(static_cast<float>(px) + jitter.x, static_cast<float>(py) + jitter.y));
    if (hit)
      h.Add(SampleHitNormal(*hit, u));
    else
      h.AddMiss();
  }
  return h;
}

}  // namespace

NormalDivergence MeasureNormalDivergence(const RenderScene& test, const RenderScene& reference,
                                         const Camera& camera, int width, int height,
                                         int rays_per_pixel, std::uint64_t seed) {
  if (width < 1 || height < 1 || rays_per_pixel < 1)
    throw std::invalid_argument("MeasureNormalDivergence: sizes and ray count must be positive");
  const PinholeRays pinhole(camera, width, height);
  NormalDivergence out;
  out.width = width, out.height = height;
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  out.jsd.assign(n, 0.0f);
  std::vector<float> floor(n, 0.0f);
  std::vector<std::uint8_t> seen(n, 0);
  const std::uint64_t other_seed = seed ^ 0x5DEECE66Dull;
  oneapi::tbb::parallel_for(0, height, [&](int py) {
    for (int px = 0; px < width; ++px) {
      const std::size_t i = static_cast<std::size_t>(py) * static_cast<std::size_t>(width) +
                            static_cast<std::size_t>(px);
      const NormalHistogram r = PixelHistogram(reference, pinhole, px, py, rays_per_pixel, seed);
      const NormalHistogram t = PixelHistogram(test, pinhole, px, py, rays_per_pixel, seed);
      const NormalHistogram r2 =
          PixelHistogram(reference, pinhole, px, py, rays_per_pixel, other_seed);
      const auto misses = static_cast<std::uint32_t>(rays_per_pixel);
      seen[i] = r.counts[NormalHistogram::kMissCell] < misses ||
                t.counts[NormalHistogram::kMissCell] < misses;
      out.jsd[i] = static_cast<float>(JensenShannonDivergence(t, r));
      floor[i] = static_cast<float>(JensenShannonDivergence(r2, r));
    }
  });
  double sum = 0, sum_floor = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (seen[i]) {
      ++out.pixels;
      sum += out.jsd[i];
      sum_floor += floor[i];
    }
  if (out.pixels > 0) {
    out.mean_jsd = sum / static_cast<double>(out.pixels);
    out.mean_jsd_floor = sum_floor / static_cast<double>(out.pixels);
  }
  return out;
}

Image NormalDivergenceHeatMap(const NormalDivergence& divergence) {
  Image image;
  image.width = divergence.width, image.height = divergence.height;
  image.rgb.resize(3 * divergence.jsd.size());
  for (std::size_t i = 0; i < divergence.jsd.size(); ++i) {
    // Blue to green over [0, 0.5], green to red over [0.5, 1].
    const float v = std::clamp(divergence.jsd[i], 0.0f, 1.0f);
    const float up = std::min(1.0f, 2 * v), down = std::max(0.0f, 2 * v - 1);
    image.rgb[3 * i + 0] = down;
    image.rgb[3 * i + 1] = up - down;
    image.rgb[3 * i + 2] = 1 - up;
  }
  return image;
}

}  // namespace svolod::runtime
