// The shared, instanced assets of the example city: smooth Catmull-Clark car cages (a lattice of
// cells shaped into a body and a cabin, wheels as rounded prisms), street lights (n-gon poles
// that subdivision rounds), trees, benches, slabs, the ground, and the displaced monument rock.
#include <algorithm>
#include <cmath>

#include "example_city_internal.h"

namespace svolod::example_city::detail {

Cage MakeCar(CarKind kind) {
  // Dimensions (m) and the cabin's cells along the 8 cells of the body's length.
  struct Shape {
    double width, length, belt, roof;
    int cabin_first, cabin_last;
    double windshield, rear;  // how far the cabin's top pulls in at the front and the back
  };
  const Shape shape = kind == CarKind::kSedan       ? Shape{1.8, 4.6, 0.98, 1.45, 2, 5, 0.6, 0.45}
                      : kind == CarKind::kHatchback ? Shape{1.72, 3.9, 0.95, 1.5, 2, 7, 0.55, 0.1}
                                                    : Shape{1.95, 4.9, 1.05, 2.0, 1, 7, 0.35, 0.05};
  const std::array<int, 3> n{4, 3, 8};
  const double ys[4] = {0.28, 0.7, shape.belt, shape.roof};
  Cage cage;
  AddLatticeSurface(
      cage, n,
      [&](int, int j, int k) { return j < 2 || (k >= shape.cabin_first && k <= shape.cabin_last); },
      [&](int i, int j, int k) {
        const double narrow = j == 3 ? 0.82 : j == 0 ? 0.94 : 1.0;
        const double x = (i / 4.0 - 0.5) * shape.width * narrow;
        double z = (k / 8.0 - 0.5) * shape.length, y = ys[j];
        if (j == 3) {  // the cabin's top: windshield and rear window slope inwards
          const double front = (shape.cabin_first / 8.0 - 0.5) * shape.length + shape.windshield;
          const double back = ((shape.cabin_last + 1) / 8.0 - 0.5) * shape.length - shape.rear;
          const double t = static_cast<double>(k - shape.cabin_first) /
                           (shape.cabin_last + 1 - shape.cabin_first);
          z = front + t * (back - front);
        }
        if (j == 2 && k == 0) y -= 0.1;               // the bonnet drops towards the front
        if (j == 1 && (k == 0 || k == 8)) z *= 0.97;  // bumpers tuck in
        return Vec3d{x, y, z};
      },
      [&](int i, int j, int k, int axis, int sign) -> std::string {
        if (j == 2 && axis != 1) return "glass";
        if (j == 0 && axis == 1 && sign < 0) return "underbody";
        if (j == 1 && axis == 2 && (i == 0 || i == 3))
          return sign < 0 && k == 0 ? "headlight" : sign > 0 && k == 7 ? "taillight" : "paint";
        return "paint";
      });
  // Semi-sharp outlines of the windows and lights: crisp at the first levels, then rounded.
  cage.CreaseMaterialBoundaries(1.5);

  // Wheels: rounded tyres (smooth 12-gon prisms with soft rims) and hub caps.
  const double radius = 0.33, tyre = 0.22;
  for (double sx : {-1.0, 1.0})
    for (double sz : {-1.0, 1.0}) {
      const double outer = sx * (0.5 * shape.width + 0.01);
      const double start = sx > 0 ? outer - tyre : outer;
      const Vec3d hub{start, radius, sz * (0.5 * shape.length - 0.85)};
      cage.UseMaterial("tyre");
      AddCylinderX(cage, hub, 12, {0, 0.04, tyre - 0.04, tyre},
                   {0.7 * radius, radius, radius, 0.7 * radius}, 2);
      cage.UseMaterial("hubcap");
      AddCylinderX(cage, hub + Vec3d{-0.01, 0, 0}, 8, {0, tyre + 0.02},
                   {0.45 * radius, 0.45 * radius}, kSharp);
    }
  return cage;
}

Cage MakeStreetLightPole() {
  Cage cage;
  cage.UseMaterial("pole");
  AddCylinder(cage, {0, 0, 0}, 10, {0, 0.7, 0.85, kLightHeight - 0.4, kLightHeight},
              {0.17, 0.16, 0.09, 0.07, 0.06});
  // The arm reaches over the road (-x) and ends above the head.
  AddCylinderX(cage, {-kLightArmReach, kLightHeight - 0.12, 0}, 8, {0, kLightArmReach + 0.05},
               {0.05, 0.05}, kSharp);
  return cage;
}

Cage MakeLampHead() {
  Cage cage;
  cage.UseMaterial("lamp");
  AddBox(cage, {-kLightArmReach - 0.35, kLightHeight - 0.3, -0.17},
         {-kLightArmReach + 0.25, kLightHeight - 0.17, 0.17});
  return cage;
}

namespace {

// A blob: a 2 x 2 x 2 lattice box pushed onto a jittered ellipsoid; smooth, no creases.
void AddBlob(Cage& cage, Rng& rng, const Vec3d& centre, const Vec3d& radii, int cells) {
  AddLatticeSurface(
      cage, {cells, cells, cells}, [](int, int, int) { return true; },
      [&](int i, int j, int k) {
        const double h = 0.5 * cells;
        const Vec3d d = NormalizeOrZero({i - h, j - h, k - h});
        const double jitter = rng.Uniform(0.85, 1.15);
        return centre +
               Vec3d{jitter * radii[0] * d[0], jitter * radii[1] * d[1], jitter * radii[2] * d[2]};
      },
      [](int, int, int, int, int) { return std::string("leaves"); });
}

}  // namespace

Cage MakeTree(std::uint64_t seed) {
  Rng rng(seed);
  Cage cage;
  cage.UseMaterial("bark");
  const double height = rng.Uniform(2.6, 3.4);
  AddCylinder(cage, {0, 0, 0}, 8, {0, 0.3, 0.5 * height, height + 0.4}, {0.2, 0.16, 0.13, 0.08}, 1);
  const double crown = height + rng.Uniform(1.2, 1.7);
  AddBlob(cage, rng, {0, crown, 0}, {1.9, 1.6, 1.9}, 2);
  for (int blob = 0; blob < 3; ++blob) {
    const double angle = 2.1 * blob + rng.Uniform(0, 1);
    AddBlob(cage, rng,
            {1.1 * std::cos(angle), crown + rng.Uniform(-0.6, 0.7), 1.1 * std::sin(angle)},
            {1.2, 1.0, 1.2}, 2);
  }
  return cage;
}

Cage MakeBench() {
  Cage cage;
  cage.UseMaterial("metal");
  for (double x : {-0.8, 0.8}) AddBox(cage, {x - 0.04, 0, -0.25}, {x + 0.04, 0.45, 0.2});
  cage.UseMaterial("wood");
  AddBox(cage, {-0.95, 0.42, -0.25}, {0.95, 0.47, 0.22});
  AddBox(cage, {-0.95, 0.5, 0.2}, {0.95, 0.9, 0.25});
  return cage;
}

Cage MakeSlab(double size_x, double size_z, double height) {
  Cage cage;
  cage.UseMaterial("slab");
  AddBox(cage, {-0.5 * size_x, -0.05, -0.5 * size_z}, {0.5 * size_x, height, 0.5 * size_z});
  return cage;
}

Cage MakePlane(double size_x, double size_z, double y) {
  Cage cage;
  cage.UseMaterial("ground");
  std::vector<std::uint32_t> quad;
  for (auto [sx, sz] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}})
    quad.push_back(cage.AddVertex({0.5 * sx * size_x, y, 0.5 * sz * size_z}));
  cage.AddFaceFacing(quad, {0, 1, 0});
  return cage;
}

Cage MakeMonumentRock(std::uint64_t seed) {
  Rng rng(seed);
  Cage cage;
  const int cells = 4;
  const Vec3d radii{2.0, 1.5, 1.7};
  // Low-frequency shape: each cage vertex on a jittered ellipsoid, the bottom cut flat (the
  // flat part stays flat under subdivision, so the rock stands on its plinth).
  AddLatticeSurface(
      cage, {cells, cells, cells}, [](int, int, int) { return true; },
      [&](int i, int j, int k) {
        const double h = 0.5 * cells;
        const Vec3d d = NormalizeOrZero({i - h, j - h + 0.8, k - h});
        const double jitter = rng.Uniform(0.82, 1.12);
        Vec3d p{jitter * radii[0] * d[0], jitter * radii[1] * d[1] + 1.1, jitter * radii[2] * d[2]};
        p[1] = std::max(p[1], 0.0);
        return p;
      },
      [](int, int, int, int, int) { return std::string("rock"); });
  // UVs: one planar projection along the (1, 1, 1) diagonal, continuous everywhere (no seams)
  // and an affine map of the positions, so the displacement map tiles over the whole rock.
  const Vec3d e1 = NormalizeOrZero({1, -1, 0}), e2 = NormalizeOrZero({1, 1, -2});
  const double tile = 4.0;  // metres per repeat of the map
  for (std::uint32_t v = 0; v < cage.vertex_count(); ++v) {
    const Vec3d& p = cage.position(v);
    cage.SetUv(v, Dot(p, e1) / tile + 0.5, Dot(p, e2) / tile + 0.5);
  }
  return cage;
}

Cage MakePlinth() {
  Cage cage;
  cage.UseMaterial("stone");
  AddCylinder(cage, {0, 0, 0}, 16, {0, 0.45}, {3.0, 3.0}, kSharp);
  AddCylinder(cage, {0, 0.4, 0}, 16, {0, 0.35}, {2.5, 2.5}, kSharp);
  return cage;
}

}  // namespace svolod::example_city::detail
