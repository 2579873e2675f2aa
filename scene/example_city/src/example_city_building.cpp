// Unique building cages: the polygons come from architectural detail in the cage itself, not
// from subdividing flat boxes. A building is one to three stacked tiers (setbacks); each tier is
// a closed facade body whose window cells are recessed (frame, four reveals and the pane), with
// band courses, a cornice and a parapet, shop fronts with doors and awnings on the street sides
// and roof structures (HVAC units, a stair bulkhead, a water tank on legs, an antenna).
// Every edge of the architecture is infinitely sharp, so Catmull-Clark keeps it exactly as
// modelled, while the round parts (the tank, the antenna) are left smooth and come out round.
#include <algorithm>
#include <cmath>

#include "example_city_internal.h"

namespace svolod::example_city::detail {
namespace {

constexpr Vec3d kSideNormal[4] = {{0, 0, 1}, {1, 0, 0}, {0, 0, -1}, {-1, 0, 0}};

// One cell of a facade: solid wall, or a window (or door) recessed by `depth`, inset from the
// cell's edges by the given margins (metres).
struct Cell {
  bool open = false;
  double left = 0, right = 0, bottom = 0, top = 0, depth = 0;
  double sill_out = 0;          // > 0: a sill box under the opening, protruding this far
  const char* pane = "window";  // material of the recessed face
  const char* wall = "wall";    // material of the cell's face (and frame)
};

// A closed rectangular body [x0, x1] x [y[0], y.back()] x [z0, z1], its perimeter divided into
// `columns[side]` cells per side and its height into the rows between consecutive y, both caps
// n-gons. The sides are walked in order 0 (+z), 1 (+x), 2 (-z), 3 (-x); `cell(side, column,
// row)` says what each cell is.
template <typename CellFn>
void AddFacadeBody(Cage& cage, double x0, double x1, double z0, double z1,
                   const std::vector<double>& y, const int (&columns)[4], CellFn cell) {
  const std::size_t first_face = cage.face_count();
  const Vec3d corners[4] = {{x0, 0, z1}, {x1, 0, z1}, {x1, 0, z0}, {x0, 0, z0}};
  std::vector<Vec3d> ring;
  std::vector<int> ring_side, ring_column;
  for (int side = 0; side < 4; ++side)
    for (int c = 0; c < columns[side]; ++c) {
      ring.push_back(corners[side] + (static_cast<double>(c) / columns[side]) *
                                         (corners[(side + 1) % 4] - corners[side]));
      ring_side.push_back(side);
      ring_column.push_back(c);
    }
  const std::size_t ring_size = ring.size(), rows = y.size() - 1;
  std::vector<std::vector<std::uint32_t>> grid(y.size());
  for (std::size_t r = 0; r < y.size(); ++r)
    for (const Vec3d& p : ring) grid[r].push_back(cage.AddVertex({p[0], y[r], p[2]}));

  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < ring_size; ++c) {
      const std::size_t next = (c + 1) % ring_size;
      const int side = ring_side[c];
      const Vec3d n = kSideNormal[side];
      const Cell spec = cell(side, ring_column[c], static_cast<int>(r));
      const std::uint32_t c00 = grid[r][c], c10 = grid[r][next], c11 = grid[r + 1][next],
                          c01 = grid[r + 1][c];
      cage.UseMaterial(spec.wall);
      if (!spec.open) {
        cage.AddFaceFacing({c00, c10, c11, c01}, n);
        continue;
      }
      const Vec3d a = ring[c], edge = ring[next] - ring[c];
      const double length = std::sqrt(Dot(edge, edge));
      const Vec3d u = (1 / length) * edge;
      const auto at = [&](double t, double height, double inset) {
        return cage.AddVertex(a + t * u + Vec3d{0, height, 0} - inset * n);
      };
      const double lo = y[r] + spec.bottom, hi = y[r + 1] - spec.top;
      const double t0 = spec.left, t1 = length - spec.right;
      const std::uint32_t i00 = at(t0, lo, 0), i10 = at(t1, lo, 0), i11 = at(t1, hi, 0),
                          i01 = at(t0, hi, 0);
      const std::uint32_t b00 = at(t0, lo, spec.depth), b10 = at(t1, lo, spec.depth),
                          b11 = at(t1, hi, spec.depth), b01 = at(t0, hi, spec.depth);
      // The frame: four quads around the opening, in the facade plane.
      cage.AddFaceFacing({c00, c10, i10, i00}, n);
      cage.AddFaceFacing({c10, c11, i11, i10}, n);
      cage.AddFaceFacing({c11, c01, i01, i11}, n);
      cage.AddFaceFacing({c01, c00, i00, i01}, n);
      // The reveals look into the opening: the sill up, the head down, the jambs sideways.
      cage.UseMaterial("reveal");
      cage.AddFaceFacing({i00, i10, b10, b00}, {0, 1, 0});
      cage.AddFaceFacing({i10, i11, b11, b10}, -1.0 * u);
      cage.AddFaceFacing({i11, i01, b01, b11}, {0, -1, 0});
      cage.AddFaceFacing({i01, i00, b00, b01}, u);
      cage.UseMaterial(spec.pane);
      cage.AddFaceFacing({b00, b10, b11, b01}, n);
      if (spec.sill_out > 0) {  // a stone sill under the opening, throwing a small shadow
        cage.UseMaterial("trim");
        const Vec3d s0 = a + (t0 - 0.08) * u + Vec3d{0, lo - 0.07, 0} - 0.03 * n;
        AddBox(cage, s0,
               s0 + (t1 - t0 + 0.16) * u + Vec3d{0, 0.07, 0} + (spec.sill_out + 0.03) * n);
      }
    }

  cage.UseMaterial("wall");
  cage.AddFaceFacing(grid.front(), {0, -1, 0});
  cage.UseMaterial("roof");
  cage.AddFaceFacing(grid.back(), {0, 1, 0});
  // Every edge of the body is sharp, not only the bends: Catmull-Clark slides smooth vertices
  // within flat regions, and on a facade of trapezoidal frame quads that folds frame triangles
  // over the openings. All-sharp, the subdivided body is exactly the cage.
  cage.CreaseFacesFrom(first_face);
}

// A horizontal band around the footprint [x0, x1] x [z0, z1], overhanging by `out`.
void AddBand(Cage& cage, double x0, double x1, double z0, double z1, double y0, double y1,
             double out) {
  AddBox(cage, {x0 - out, y0, z0 - out}, {x1 + out, y1, z1 + out});
}

// A parapet: four boxes on the roof edge, mitred so that they do not overlap at the corners.
void AddParapet(Cage& cage, double x0, double x1, double z0, double z1, double y0, double height,
                double thickness) {
  const double y1 = y0 + height;
  AddBox(cage, {x0, y0, z1 - thickness}, {x1, y1, z1});
  AddBox(cage, {x0, y0, z0}, {x1, y1, z0 + thickness});
  AddBox(cage, {x0, y0, z0 + thickness}, {x0 + thickness, y1, z1 - thickness});
  AddBox(cage, {x1 - thickness, y0, z0 + thickness}, {x1, y1, z1 - thickness});
}

// A slanted awning over a shop window of the given side: a box leaning out from the wall.
void AddAwning(Cage& cage, const Vec3d& left, const Vec3d& right, const Vec3d& n, double depth,
               double drop) {
  const Vec3d down{0, -drop, 0}, thick{0, 0.12, 0};
  const Vec3d p[8] = {left,
                      right,
                      right + depth * n + down,
                      left + depth * n + down,
                      left + thick,
                      right + thick,
                      right + depth * n + down + thick,
                      left + depth * n + down + thick};
  std::uint32_t v[8];
  for (int k = 0; k < 8; ++k) v[k] = cage.AddVertex(p[k]);
  const Vec3d side = NormalizeOrZero(right - left), outward = NormalizeOrZero(n + Vec3d{0, 0.5, 0});
  const std::vector<std::vector<std::uint32_t>> faces = {
      {v[0], v[1], v[2], v[3]}, {v[4], v[5], v[6], v[7]}, {v[0], v[1], v[5], v[4]},
      {v[3], v[2], v[6], v[7]}, {v[0], v[3], v[7], v[4]}, {v[1], v[2], v[6], v[5]}};
  const Vec3d facing[6] = {{0, -1, 0}, {0, 1, 0}, -1.0 * n, outward, -1.0 * side, side};
  for (int f = 0; f < 6; ++f) {
    cage.AddFaceFacing(faces[f], facing[f]);
    cage.CreaseLoop(faces[f]);
  }
}

// A water tank on four legs: the barrel is a smooth 12-gon prism that subdivision rounds.
void AddWaterTank(Cage& cage, double x, double z, double y, double radius, double height) {
  cage.UseMaterial("metal");
  const double leg = 0.18, lift = 1.8;
  for (double sx : {-0.6, 0.6})
    for (double sz : {-0.6, 0.6})
      AddBox(cage, {x + sx * radius - leg, y, z + sz * radius - leg},
             {x + sx * radius + leg, y + lift, z + sz * radius + leg});
  cage.UseMaterial("tank");
  AddCylinder(cage, {x, y + lift, z}, 12, {0, height * 0.5, height, height + 0.7},
              {radius, radius, radius, 0.25 * radius});
}

}  // namespace

Cage MakeBuilding(std::uint64_t seed, const BuildingStyle& style) {
  Rng rng(seed);
  Cage cage;
  const bool on_street[4] = {(style.street_sides & 1u) != 0, (style.street_sides & 2u) != 0,
                             (style.street_sides & 4u) != 0, (style.street_sides & 8u) != 0};
  // Footprint: flush with the sidewalk on street sides, small gaps to the neighbouring lots.
  double margin[4];
  for (int side = 0; side < 4; ++side)
    margin[side] = on_street[side] ? rng.Uniform(0, 0.4) : rng.Uniform(0.4, 1.8);
  double x0 = -0.5 * style.lot_x + margin[3], x1 = 0.5 * style.lot_x - margin[1];
  double z0 = -0.5 * style.lot_z + margin[2], z1 = 0.5 * style.lot_z - margin[0];

  const int floors = rng.Int(style.min_floors, style.max_floors);
  const double ground_height = rng.Uniform(4.0, 4.8), floor_height = rng.Uniform(3.1, 3.7);
  const double bay = rng.Uniform(2.2, 3.4);
  const double window_width = rng.Uniform(0.45, 0.72), sill = rng.Uniform(0.75, 1.0);
  const double head = rng.Uniform(0.3, 0.6), depth = rng.Uniform(0.15, 0.35);
  const int door_every = rng.Int(3, 6), band_every = rng.Int(3, 5);
  const bool has_bands = rng.Chance(0.7), has_awnings = rng.Chance(0.55);
  const double sill_out = rng.Chance(0.65) ? rng.Uniform(0.05, 0.12) : 0.0;
  const double band_out = rng.Uniform(0.1, 0.25), cornice_out = rng.Uniform(0.3, 0.6);

  // Setbacks: tall buildings step back once or twice, each tier a body of its own.
  std::vector<int> tier_floors = {floors};
  if (floors >= 8 && rng.Chance(0.6)) {
    const int tiers = floors >= 12 && rng.Chance(0.5) ? 3 : 2;
    tier_floors.assign(tiers, 0);
    int left = floors;
    for (int t = 0; t < tiers; ++t) {
      tier_floors[t] = t + 1 == tiers ? left : std::max(3, left * rng.Int(5, 7) / 10);
      left -= tier_floors[t];
    }
    if (left < 0 || tier_floors.back() < 2) tier_floors = {floors};
  }

  double base = 0;
  for (std::size_t tier = 0; tier < tier_floors.size(); ++tier) {
    if (tier > 0) {
      const double inset_x = rng.Uniform(1.5, 3.5), inset_z = rng.Uniform(1.5, 3.5);
      if (x1 - x0 - 2 * inset_x < 6 || z1 - z0 - 2 * inset_z < 6) break;
      x0 += inset_x, x1 -= inset_x, z0 += inset_z, z1 -= inset_z;
    }
    // Row heights: the ground floor is taller (shops) on the first tier only.
    std::vector<double> y = {tier == 0 ? 0.0 : base - 0.05};
    for (int f = 0; f < tier_floors[tier]; ++f)
      y.push_back(y.back() + (tier == 0 && f == 0 ? ground_height : floor_height));
    int columns[4];
    const double length[4] = {x1 - x0, z1 - z0, x1 - x0, z1 - z0};
    for (int side = 0; side < 4; ++side)
      columns[side] = std::max(1, static_cast<int>(std::lround(length[side] / bay)));
    const bool shops = tier == 0;
    AddFacadeBody(cage, x0, x1, z0, z1, y, columns, [&](int side, int column, int row) {
      Cell cell;
      const double cell_width = length[side] / columns[side];
      if (side == style.blank_side) {
        cell.wall = "blank";  // a windowless, bright wall: the bounce light next to the camera
        return cell;
      }
      cell.open = true;
      cell.depth = depth;
      if (shops && row == 0 && on_street[side]) {
        const bool door = column % door_every == door_every / 2;
        cell.left = cell.right = door ? 0.5 * cell_width - 0.6 : 0.25;
        cell.bottom = door ? 0.12 : 0.55;
        cell.top = 0.7;
        cell.depth = 0.3;
        cell.pane = door ? "door" : "shopfront";
        return cell;
      }
      const double height = (y[row + 1] - y[row]);
      cell.left = cell.right = 0.5 * (1 - window_width) * cell_width;
      cell.bottom = std::min(sill, 0.35 * height);
      cell.top = std::min(head, 0.25 * height);
      cell.sill_out = sill_out;
      return cell;
    });

    // Band courses between floors, a cornice and a parapet at the top of the tier.
    cage.UseMaterial("trim");
    if (has_bands)
      for (std::size_t row = 1; row + 1 < y.size(); ++row)
        if ((tier == 0 && row == 1) || row % static_cast<std::size_t>(band_every) == 0)
          AddBand(cage, x0, x1, z0, z1, y[row] - 0.3, y[row], band_out);
    const double top = y.back();
    AddBand(cage, x0, x1, z0, z1, top - 0.6, top - 0.02, cornice_out);  // below the roof cap
    cage.UseMaterial("wall");
    AddParapet(cage, x0, x1, z0, z1, top - 0.02, rng.Uniform(0.7, 1.1), 0.3);

    // Awnings over the shop windows of the street sides.
    if (shops && has_awnings)
      for (int side = 0; side < 4; ++side) {
        if (!on_street[side] || side == style.blank_side) continue;
        const Vec3d corners[4] = {{x0, 0, z1}, {x1, 0, z1}, {x1, 0, z0}, {x0, 0, z0}};
        const Vec3d a = corners[side], edge = corners[(side + 1) % 4] - corners[side];
        cage.UseMaterial("awning");
        for (int column = 0; column < columns[side]; ++column) {
          if (column % door_every == door_every / 2) continue;
          const double t0 = (column + 0.1) / columns[side], t1 = (column + 0.9) / columns[side];
          const Vec3d lift{0, ground_height - 0.35, 0};
          AddAwning(cage, a + t0 * edge + lift, a + t1 * edge + lift, kSideNormal[side], 1.3, 0.45);
        }
      }
    base = top;
  }

  // Roof structures on the top tier: HVAC units, maybe a bulkhead, a tank and an antenna.
  // Everything standing on the roof starts 2 cm below it, so no face lies in the roof's plane.
  const double roof = base - 0.02, cx = 0.5 * (x0 + x1), cz = 0.5 * (z0 + z1);
  const double hx = 0.5 * (x1 - x0) - 1.2, hz = 0.5 * (z1 - z0) - 1.2;
  cage.UseMaterial("metal");
  for (int unit = rng.Int(1, 3); unit > 0; --unit) {
    const double sx = rng.Uniform(0.8, 2.0), sz = rng.Uniform(0.8, 2.0);
    const double px = cx + rng.Uniform(-1, 1) * std::max(0.0, hx - sx);
    const double pz = cz + rng.Uniform(-1, 1) * std::max(0.0, hz - sz);
    AddBox(cage, {px - sx, roof, pz - sz}, {px + sx, roof + rng.Uniform(1.2, 2.2), pz + sz});
  }
  if (rng.Chance(0.6)) {
    cage.UseMaterial("wall");
    const double px = cx + 0.5 * std::max(0.0, hx - 1.6) * rng.Uniform(-1, 1);
    AddBox(cage, {px - 1.6, roof, cz - 1.6}, {px + 1.6, roof + 2.8, cz + 1.6});
  }
  if (rng.Chance(0.4) && hx > 2.5 && hz > 2.5)
    AddWaterTank(cage, cx + 0.5 * hx, cz - 0.5 * hz, roof, rng.Uniform(1.2, 1.8),
                 rng.Uniform(2.5, 3.5));
  if (rng.Chance(0.3)) {
    cage.UseMaterial("metal");
    AddCylinder(cage, {cx - 0.5 * hx, roof, cz + 0.5 * hz}, 8, {0, rng.Uniform(6, 10)},
                {0.08, 0.05});
  }
  return cage;
}

}  // namespace svolod::example_city::detail
