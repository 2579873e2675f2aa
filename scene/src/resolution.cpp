#include "svolod/scene/resolution.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace svolod::scene {

double DistanceToBox(Vec3d point, const Box3d& box) {
  double sum = 0;
  for (int a = 0; a < 3; ++a) {
    const double d = std::max({box.min[a] - point[a], 0.0, point[a] - box.max[a]});
    sum += d * d;
  }
  return std::sqrt(sum);
}

double RayDiameter(const PinholeView& view, double distance) {
  // One pixel subtends 2 tan(fov/2) / H at unit distance.
  return distance * 2.0 * std::tan(0.5 * view.vertical_fov_radians) / view.image_height;
}

double RequiredResolution(const PinholeView& view, const Box3d& box) {
  const double extent = MaxComponent(box.Diagonal());
  const double d = RayDiameter(view, DistanceToBox(view.eye, box));
  if (!(d > 0)) return std::numeric_limits<double>::infinity();
  return extent / d;
}

bool PassesLodTest(double vres, double lambda, double vmax) {
  return vres <= lambda * vmax;
}

std::uint32_t BakeResolution(double vres, double lambda, std::uint32_t vmax) {
  const double wanted = (lambda > 0 && std::isfinite(vres))
                            ? std::clamp(vres / lambda, 1.0, static_cast<double>(vmax))
                            : static_cast<double>(vmax);
  // Rounded up, less a rounding error's worth: Eq. 1 of a box 2 wide with d = 0.2 is 10 to the
  // last bit, not 11.
  return static_cast<std::uint32_t>(
      std::clamp(std::ceil(wanted * (1 - 1e-9)), 1.0, static_cast<double>(std::max(1u, vmax))));
}

}  // namespace svolod::scene
