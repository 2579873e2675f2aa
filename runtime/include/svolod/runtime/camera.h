// The camera of a view: where it stands, what it looks at, its lens. Its own header, so that
// what only needs a view (scene/lod_selection.h's Eq. 1) does not include the path tracer.
#pragma once

#include <string>

#include "svolod/runtime/math.h"

namespace svolod::runtime {

// A perspective camera; with aperture_radius > 0 a thin lens (PBR 4th ed. Section 5.2.3): rays
// leave a point on the lens disk of that radius (world units), drawn with Shirley and Chiu's
// concentric mapping, towards the point where the pinhole ray through the pixel meets the plane
// of focus, focus_distance in front of the eye along the view axis (0: the distance from eye to
// target). Points on that plane stay sharp; a point at distance z blurs into a disk of radius
// aperture_radius |z - focus| / z on the plane of focus. aperture_radius = 0 is the pinhole
// camera, and the same image bit for bit.
struct Camera {
  Vec3f eye{0, 0, 5}, target{0, 0, 0}, up{0, 1, 0};
  float vertical_fov_degrees = 40;
  float aperture_radius = 0;
  float focus_distance = 0;
};

// What makes a camera untraceable, as a phrase ("the eye equals the target"), or "" for none:
// non-finite or out-of-range values (beyond format::kMaxCoordinate), eye at the target, an up
// vector of zero length or along the view, a field of view outside (0, 180) degrees, a negative
// aperture or focus distance.
std::string CameraProblem(const Camera& camera);

// A camera that frames the scene's bounds from the front-right-above.
Camera FrameBounds(Vec3f lo, Vec3f hi, float vertical_fov_degrees = 40);

}  // namespace svolod::runtime
