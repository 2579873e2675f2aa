// The OBJ cage builder of the example city and the primitives its assets are made of: boxes,
// prisms that subdivision rounds into cylinders, and lattice surfaces (the cars, the rock).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "example_city_internal.h"

namespace svolod::example_city::detail {

std::uint64_t HashSeed(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  // Each word goes through a splitmix64 round, so nearby inputs (block 1 vs 2) decorrelate.
  std::uint64_t h = seed;
  for (std::uint64_t word : {a, b, c}) {
    Rng mix(h ^ (word * 0xd1342543de82ef95ull));
    h = mix.Next();
  }
  return h;
}

Vec3d NormalizeOrZero(const Vec3d& a) {
  const double length = std::sqrt(Dot(a, a));
  return length > 0 ? (1 / length) * a : a;
}

std::string FormatNumber(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", decimals, value);
  std::string s = text;
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

std::uint32_t Cage::AddVertex(const Vec3d& p) {
  positions_.push_back(p);
  if (!uvs_.empty()) uvs_.push_back({0, 0});
  return static_cast<std::uint32_t>(positions_.size() - 1);
}

void Cage::SetUv(std::uint32_t v, double u, double w) {
  if (uvs_.size() < positions_.size()) uvs_.resize(positions_.size(), {0, 0});
  uvs_[v] = {u, w};
}

void Cage::UseMaterial(const std::string& name) {
  const auto found = std::find(material_names_.begin(), material_names_.end(), name);
  current_material_ = static_cast<std::uint32_t>(found - material_names_.begin());
  if (found == material_names_.end()) material_names_.push_back(name);
}

void Cage::AddFace(const std::vector<std::uint32_t>& vertices) {
  if (material_names_.empty()) UseMaterial("default");
  face_sizes_.push_back(static_cast<std::uint32_t>(vertices.size()));
  face_vertices_.insert(face_vertices_.end(), vertices.begin(), vertices.end());
  face_materials_.push_back(current_material_);
}

void Cage::AddFaceFacing(std::vector<std::uint32_t> vertices, const Vec3d& outward) {
  // Newell's normal: robust for any planar polygon, whatever its first corner looks like.
  Vec3d normal{0, 0, 0};
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const Vec3d& p = positions_[vertices[i]];
    const Vec3d& q = positions_[vertices[(i + 1) % vertices.size()]];
    normal = normal + Vec3d{(p[1] - q[1]) * (p[2] + q[2]), (p[2] - q[2]) * (p[0] + q[0]),
                            (p[0] - q[0]) * (p[1] + q[1])};
  }
  if (Dot(normal, outward) < 0) std::reverse(vertices.begin(), vertices.end());
  AddFace(vertices);
}

void Cage::AddCrease(std::uint32_t a, std::uint32_t b, double sharpness) {
  if (sharpness > 0 && a != b) creases_.push_back({std::min(a, b), std::max(a, b), sharpness});
}

void Cage::CreaseLoop(const std::vector<std::uint32_t>& loop, double sharpness) {
  for (std::size_t i = 0; i < loop.size(); ++i)
    AddCrease(loop[i], loop[(i + 1) % loop.size()], sharpness);
}

void Cage::CreaseFacesFrom(std::size_t first_face, double sharpness) {
  std::size_t corner = 0;
  for (std::size_t f = 0; f < first_face; ++f) corner += face_sizes_[f];
  for (std::size_t f = first_face; f < face_sizes_.size(); corner += face_sizes_[f++])
    for (std::size_t k = 0; k < face_sizes_[f]; ++k)
      AddCrease(face_vertices_[corner + k], face_vertices_[corner + (k + 1) % face_sizes_[f]],
                sharpness);
}

void Cage::CreaseMaterialBoundaries(double sharpness) {
  std::vector<std::array<std::uint32_t, 3>> edges;  // (low vertex, high vertex, material)
  for (std::size_t f = 0, corner = 0; f < face_sizes_.size(); corner += face_sizes_[f++])
    for (std::size_t k = 0; k < face_sizes_[f]; ++k) {
      const std::uint32_t a = face_vertices_[corner + k];
      const std::uint32_t b = face_vertices_[corner + (k + 1) % face_sizes_[f]];
      edges.push_back({std::min(a, b), std::max(a, b), face_materials_[f]});
    }
  std::sort(edges.begin(), edges.end());
  for (std::size_t e = 0; e + 1 < edges.size(); ++e)
    if (edges[e][0] == edges[e + 1][0] && edges[e][1] == edges[e + 1][1] &&
        edges[e][2] != edges[e + 1][2])
      AddCrease(edges[e][0], edges[e][1], sharpness);
}

std::string Cage::ToObj(const std::string& comment) const {
  std::string out;
  out.reserve(positions_.size() * 28 + face_vertices_.size() * 8 + creases_.size() * 12 + 256);
  out += "# " + comment + "\n";
  for (const Vec3d& p : positions_)
    out += "v " + FormatNumber(p[0]) + ' ' + FormatNumber(p[1]) + ' ' + FormatNumber(p[2]) + '\n';
  const bool has_uvs = !uvs_.empty();
  for (std::size_t v = 0; has_uvs && v < positions_.size(); ++v)
    out += "vt " + FormatNumber(uvs_[v][0], 5) + ' ' + FormatNumber(uvs_[v][1], 5) + '\n';

  // Faces grouped by material (stable: face order within a material is kept), so each usemtl is
  // written once; the face order does not change the subdivision surface.
  std::vector<std::size_t> first_corner(face_sizes_.size());
  for (std::size_t f = 0, corner = 0; f < face_sizes_.size(); corner += face_sizes_[f++])
    first_corner[f] = corner;
  std::vector<std::size_t> order(face_sizes_.size());
  for (std::size_t f = 0; f < order.size(); ++f) order[f] = f;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return face_materials_[a] < face_materials_[b];
  });
  std::uint32_t written_material = UINT32_MAX;
  for (std::size_t f : order) {
    if (face_materials_[f] != written_material) {
      written_material = face_materials_[f];
      out += "usemtl " + material_names_[written_material] + '\n';
    }
    out += 'f';
    for (std::size_t k = 0; k < face_sizes_[f]; ++k) {
      const std::string index = std::to_string(face_vertices_[first_corner[f] + k] + 1);
      out += ' ' + index;
      if (has_uvs) out += '/' + index;
    }
    out += '\n';
  }

  // Crease tags, each edge once (its largest sharpness), grouped by sharpness, a few dozen
  // edges per line so that no line grows without bound.
  std::vector<Edge> edges = creases_;
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
    return x.a != y.a ? x.a < y.a : x.b != y.b ? x.b < y.b : x.sharpness > y.sharpness;
  });
  edges.erase(std::unique(edges.begin(), edges.end(),
                          [](const Edge& x, const Edge& y) { return x.a == y.a && x.b == y.b; }),
              edges.end());
  std::stable_sort(edges.begin(), edges.end(),
                   [](const Edge& x, const Edge& y) { return x.sharpness < y.sharpness; });
  constexpr std::size_t kEdgesPerLine = 32;
  for (std::size_t begin = 0; begin < edges.size();) {
    std::size_t end = begin;
    while (end < edges.size() && end - begin < kEdgesPerLine &&
           edges[end].sharpness == edges[begin].sharpness)
      ++end;
    out += "t crease " + std::to_string(2 * (end - begin)) + "/1/0";
    for (std::size_t e = begin; e < end; ++e)
      out += ' ' + std::to_string(edges[e].a) + ' ' + std::to_string(edges[e].b);
    out += ' ' + FormatNumber(edges[begin].sharpness) + '\n';
    begin = end;
  }
  return out;
}

void AddBox(Cage& cage, const Vec3d& p, const Vec3d& q, double sharpness) {
  const Vec3d lo{std::min(p[0], q[0]), std::min(p[1], q[1]), std::min(p[2], q[2])};
  const Vec3d hi{std::max(p[0], q[0]), std::max(p[1], q[1]), std::max(p[2], q[2])};
  std::uint32_t v[8];
  for (int k = 0; k < 8; ++k)
    v[k] = cage.AddVertex({k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]});
  // The four corners of the face at the low (side 0) or high (side 1) end of each axis.
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      std::vector<std::uint32_t> face;
      const int b = 1 << ((axis + 1) % 3), c = 1 << ((axis + 2) % 3), a = side << axis;
      for (int corner : {0, b, b | c, c}) face.push_back(v[a | corner]);
      Vec3d outward{0, 0, 0};
      outward[axis] = side ? 1 : -1;
      cage.AddFaceFacing(face, outward);
      cage.CreaseLoop(face, sharpness);
    }
}

namespace {

// A prism along `axis` from `base`, rings of the given radii at the given offsets; u and v span
// the ring plane.
void AddPrism(Cage& cage, const Vec3d& base, const Vec3d& axis, const Vec3d& u, const Vec3d& v,
              int sides, const std::vector<double>& offsets, const std::vector<double>& radii,
              double rim_sharpness) {
  if (offsets.size() < 2 || radii.size() != offsets.size() || sides < 3)
    throw std::logic_error("AddPrism: needs two rings or more, one radius each, 3 sides or more");
  std::vector<std::vector<std::uint32_t>> rings(offsets.size());
  for (std::size_t r = 0; r < offsets.size(); ++r)
    for (int k = 0; k < sides; ++k) {
      const double angle = 2 * std::numbers::pi * k / sides;
      rings[r].push_back(cage.AddVertex(base + offsets[r] * axis +
                                        (radii[r] * std::cos(angle)) * u +
                                        (radii[r] * std::sin(angle)) * v));
    }
  for (std::size_t r = 0; r + 1 < rings.size(); ++r)
    for (int k = 0; k < sides; ++k) {
      const int next = (k + 1) % sides;
      const double mid = 2 * std::numbers::pi * (k + 0.5) / sides;
      cage.AddFaceFacing({rings[r][k], rings[r][next], rings[r + 1][next], rings[r + 1][k]},
                         std::cos(mid) * u + std::sin(mid) * v);
    }
  cage.AddFaceFacing(rings.front(), -1.0 * axis);
  cage.AddFaceFacing(rings.back(), axis);
  cage.CreaseLoop(rings.front(), rim_sharpness);
  cage.CreaseLoop(rings.back(), rim_sharpness);
}

}  // namespace

void AddCylinder(Cage& cage, const Vec3d& base, int sides, const std::vector<double>& heights,
                 const std::vector<double>& radii, double rim_sharpness) {
  AddPrism(cage, base, {0, 1, 0}, {1, 0, 0}, {0, 0, -1}, sides, heights, radii, rim_sharpness);
}

void AddCylinderX(Cage& cage, const Vec3d& start, int sides, const std::vector<double>& offsets,
                  const std::vector<double>& radii, double rim_sharpness) {
  AddPrism(cage, start, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, sides, offsets, radii, rim_sharpness);
}

std::vector<std::uint32_t> AddLatticeSurface(
    Cage& cage, const std::array<int, 3>& n, const std::function<bool(int, int, int)>& occupied,
    const std::function<Vec3d(int, int, int)>& place,
    const std::function<std::string(int, int, int, int, int)>& material) {
  const auto point_index = [&](int i, int j, int k) {
    return (static_cast<std::size_t>(k) * (n[1] + 1) + j) * (n[0] + 1) + i;
  };
  std::vector<std::uint32_t> vertex(point_index(n[0], n[1], n[2]) + 1, UINT32_MAX);
  const auto vertex_at = [&](std::array<int, 3> p) {
    std::uint32_t& v = vertex[point_index(p[0], p[1], p[2])];
    if (v == UINT32_MAX) v = cage.AddVertex(place(p[0], p[1], p[2]));
    return v;
  };
  const auto inside = [&](std::array<int, 3> c) {
    for (int axis = 0; axis < 3; ++axis)
      if (c[axis] < 0 || c[axis] >= n[axis]) return false;
    return occupied(c[0], c[1], c[2]);
  };
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        if (!occupied(i, j, k)) continue;
        for (int axis = 0; axis < 3; ++axis)
          for (int sign : {-1, 1}) {
            std::array<int, 3> neighbour{i, j, k};
            neighbour[axis] += sign;
            if (inside(neighbour)) continue;
            // The face's corners in the plane of the other two axes b, c; e_b x e_c = e_axis,
            // so (0,0), (1,0), (1,1), (0,1) is counter-clockwise seen from +axis.
            const int b = (axis + 1) % 3, c = (axis + 2) % 3;
            std::array<int, 3> corner{i, j, k};
            if (sign > 0) corner[axis] += 1;
            std::vector<std::uint32_t> face;
            for (auto [db, dc] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 1}}) {
              std::array<int, 3> p = corner;
              p[b] += db;
              p[c] += dc;
              face.push_back(vertex_at(p));
            }
            if (sign < 0) std::reverse(face.begin(), face.end());
            cage.UseMaterial(material(i, j, k, axis, sign));
            cage.AddFace(face);
          }
      }
  return vertex;
}

}  // namespace svolod::example_city::detail
