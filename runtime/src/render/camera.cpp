#include "svolod/runtime/camera.h"

#include <cmath>

#include "svolod/format/limits.h"

namespace svolod::runtime {

std::string CameraProblem(const Camera& c) {
  const auto bad_point = [](Vec3f p) {
    return !(std::abs(p.x) <= format::kMaxCoordinate && std::abs(p.y) <= format::kMaxCoordinate &&
             std::abs(p.z) <= format::kMaxCoordinate);
  };
  if (bad_point(c.eye)) return "the eye is not finite or beyond 1e15";
  if (bad_point(c.target)) return "the target is not finite or beyond 1e15";
  if (bad_point(c.up)) return "the up vector is not finite";
  const Vec3f view = c.target - c.eye;
  if (!(Length(view) > 0)) return "the eye equals the target";
  if (!(Length(Cross(Normalize(view), c.up)) > 1e-6f * Length(c.up)))
    return "the up vector is zero or along the view direction";
  if (!(c.vertical_fov_degrees > 0 && c.vertical_fov_degrees < 180))
    return "the field of view " + std::to_string(c.vertical_fov_degrees) +
           " is not between 0 and 180 degrees";
  if (!(c.aperture_radius >= 0 && c.aperture_radius <= format::kMaxCoordinate))
    return "the aperture " + std::to_string(c.aperture_radius) + " is negative or out of range";
  if (!(c.focus_distance >= 0 && c.focus_distance <= format::kMaxCoordinate))
    return "the focus distance " + std::to_string(c.focus_distance) +
           " is negative or out of range";
  return "";
}

Camera FrameBounds(Vec3f lo, Vec3f hi, float vertical_fov_degrees) {
  const Vec3f centre = (lo + hi) * 0.5f;
  const float radius = 0.5f * Length(hi - lo);
  const float distance = radius / std::sin(0.5f * vertical_fov_degrees * kPi / 180) * 1.05f;
  Camera c;
  c.target = centre;
  c.eye = centre + Normalize(Vec3f{0.45f, 0.35f, 1.0f}) * distance;
  c.up = {0, 1, 0};
  c.vertical_fov_degrees = vertical_fov_degrees;
  return c;
}

}  // namespace svolod::runtime
