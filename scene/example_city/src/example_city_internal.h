// Shared pieces of the example city generator (example_city*.cpp): a fixed PRNG, a small OBJ cage
// builder with the primitives the assets are made of, and the asset generators themselves.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "svolod/math/vecmath.h"

namespace svolod::example_city::detail {

// splitmix64 (Steele et al. 2014): tiny, fixed and identical on every standard library, unlike
// the std:: distributions, so a seed gives the same city everywhere.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1), from the top 53 bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [lo, hi].
  int Int(int lo, int hi) {
    return lo + static_cast<int>(Next() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  bool Chance(double p) { return Uniform() < p; }

 private:
  std::uint64_t state_;
};

// A seed for one object of the city, so that each object's randomness is independent of how many
// numbers the others drew (editing a block's generator does not reshuffle the whole city).
std::uint64_t HashSeed(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0,
                       std::uint64_t c = 0);

// The unit vector along a, or a itself when it is zero (a degenerate cage edge stays degenerate).
Vec3d NormalizeOrZero(const Vec3d& a);

// OpenSubdiv's Sdc::Crease::SHARPNESS_INFINITE: an edge that stays sharp at every level.
inline constexpr double kSharp = 10;

// A polygon cage under construction, written as OBJ text. Faces carry a material name (written
// as usemtl, replaced by scene materials through the mesh's "materials" map), edges may carry
// OpenSubdiv crease sharpness (written as "t crease" tags with 0-based vertex indices).
class Cage {
 public:
  std::uint32_t AddVertex(const Vec3d& p);
  // Optional per-vertex UVs (written as vt with the vertex's index): all vertices or none.
  void SetUv(std::uint32_t v, double u, double w);
  void UseMaterial(const std::string& name);
  // Appends a face with the given vertex order (counter-clockwise seen from outside).
  void AddFace(const std::vector<std::uint32_t>& vertices);
  // Appends a planar face, reversing the order when its normal points away from `outward`,
  // so that builders state which way a face looks instead of tracking winding by hand.
  void AddFaceFacing(std::vector<std::uint32_t> vertices, const Vec3d& outward);
  void AddCrease(std::uint32_t a, std::uint32_t b, double sharpness = kSharp);
  // Creases the edges of the face loop a-b-c-...-a.
  void CreaseLoop(const std::vector<std::uint32_t>& loop, double sharpness = kSharp);
  // Creases every edge of the faces from `first_face` on (a part that must keep its exact shape).
  void CreaseFacesFrom(std::size_t first_face, double sharpness = kSharp);
  // Creases every edge between two faces of different materials (window outlines of a car).
  void CreaseMaterialBoundaries(double sharpness);

  std::size_t vertex_count() const { return positions_.size(); }
  std::size_t face_count() const { return face_sizes_.size(); }
  const Vec3d& position(std::uint32_t v) const { return positions_[v]; }
  // Material names in first-use order (what the scene's "materials" map must cover).
  const std::vector<std::string>& materials() const { return material_names_; }

  // OBJ text: a comment line, v (and vt), then the faces grouped by material (one usemtl each,
  // face order kept within a material), then the crease tags. Coordinates are printed with
  // millimetre precision ("%.3f", trailing zeros dropped), so the text is the same on every
  // platform for the same numbers.
  std::string ToObj(const std::string& comment) const;

 private:
  std::vector<Vec3d> positions_;
  std::vector<std::array<double, 2>> uvs_;
  std::vector<std::uint32_t> face_sizes_, face_vertices_, face_materials_;
  std::vector<std::string> material_names_;
  std::uint32_t current_material_ = 0;
  struct Edge {
    std::uint32_t a, b;
    double sharpness;
  };
  std::vector<Edge> creases_;
};

// Formats a number as the OBJ writer does ("%.<decimals>f", trailing zeros and "-0" removed).
std::string FormatNumber(double value, int decimals = 3);

// --- primitives (example_city_cage.cpp) -----------------------------------------------------

// An axis-aligned box with opposite corners p and q (in any order), 6 quads, every edge creased
// with `sharpness` (kSharp: a box that subdivision keeps a box).
void AddBox(Cage& cage, const Vec3d& p, const Vec3d& q, double sharpness = kSharp);

// A vertical prism around `base` (bottom centre): `sides`-gon rings at the given heights above
// base with the given radii (two rings or more), closed with n-gon caps. The cap rims are
// creased with rim_sharpness; the vertical edges are left smooth, so Catmull-Clark rounds the
// polygon into a circle (a 12-gon pole at level 2 is visually round).
void AddCylinder(Cage& cage, const Vec3d& base, int sides, const std::vector<double>& heights,
                 const std::vector<double>& radii, double rim_sharpness = kSharp);

// A cylinder along x (a wheel, a tube): like AddCylinder but the axis is +x from `start`.
void AddCylinderX(Cage& cage, const Vec3d& start, int sides, const std::vector<double>& offsets,
                  const std::vector<double>& radii, double rim_sharpness);

// The boundary of a set of cells of an n[0] x n[1] x n[2] lattice as a closed quad mesh with
// shared vertices (manifold as long as occupied cells never touch only along an edge or a
// corner). `occupied(i, j, k)` says which cells belong; `place(i, j, k)` maps lattice points to
// positions; `material(i, j, k, axis, sign)` names the material of the face of cell (i, j, k)
// looking along +/- axis. Returns the vertex of each lattice point (UINT32_MAX where unused).
std::vector<std::uint32_t> AddLatticeSurface(
    Cage& cage, const std::array<int, 3>& n, const std::function<bool(int, int, int)>& occupied,
    const std::function<Vec3d(int, int, int)>& place,
    const std::function<std::string(int, int, int, int, int)>& material);

// --- assets (example_city_building.cpp, example_city_props.cpp) -----------------------------

// A unique building on a lot of size lot_x x lot_z (centred on the origin, ground at y = 0).
// `street_sides` has bit s set when side s faces a street (0: +z, 1: +x, 2: -z, 3: -x): those get
// shop fronts, doors and awnings. `blank_side` (-1: none) is a windowless, bright side: the
// off-screen bounce wall next to the camera.
struct BuildingStyle {
  double lot_x = 18, lot_z = 20;
  unsigned street_sides = 0;
  int blank_side = -1;
  int min_floors = 3, max_floors = 14;
};
Cage MakeBuilding(std::uint64_t seed, const BuildingStyle& style);

enum class CarKind { kSedan, kHatchback, kVan };
Cage MakeCar(CarKind kind);  // length along z (front towards -z), on the ground at y = 0
Cage MakeStreetLightPole();  // pole at the origin, arm towards -x (over the road)
Cage MakeLampHead();         // the emissive head, at the end of the pole's arm
Cage MakeTree(std::uint64_t seed);
Cage MakeBench();
Cage MakeSlab(double size_x, double size_z, double height);  // a sidewalk or lawn slab
Cage MakePlane(double size_x, double size_z, double y);      // the ground
Cage MakeMonumentRock(std::uint64_t seed);                   // the displaced hero object, with UVs
Cage MakePlinth();

// Street-light arm reach and head height, so that the city places the head where the pole ends.
inline constexpr double kLightArmReach = 1.6, kLightHeight = 7.0;

// --- the city (example_city_layout.cpp) -------------------------------------------------------

// A node of the scene's hierarchy; transforms are a translation and a rotation about +y.
struct Node {
  std::string name, mesh;  // mesh empty: a group
  Vec3d translate{0, 0, 0};
  double yaw_degrees = 0;
  double lambda = -1;  // < 0: inherited
  std::vector<Node> children;
};

struct MeshAsset {
  std::string name, path;  // path relative to the scene directory
  int subdiv = 0;
  std::string material;                                        // one material for every face
  std::vector<std::pair<std::string, std::string>> materials;  // file material -> scene material
  std::string displace_map;                                    // empty: none
  double displace_scale = 0, displace_bias = 0;
};

struct OutputFile {
  std::string path;  // relative to the scene directory
  std::vector<std::byte> bytes;
};

struct City {
  Node root;
  std::vector<MeshAsset> meshes;
  std::vector<OutputFile> files;  // meshes/*.obj and textures/*.png
  Vec3d eye, target;
  Vec3d ground_size{0, 0, 0};  // x and z extent of the ground plane, which covers the whole city
};

// Lays out blocks, buildings, props and traffic and generates every asset's file. Throws
// std::invalid_argument for options out of range.
City BuildCity(int blocks_x, int blocks_z, std::uint64_t seed);

// A tileable fractal value-noise height map, `size` x `size`, 16-bit single-channel PNG bytes.
std::vector<std::byte> MakeHeightMapPng(std::uint64_t seed, int size);

}  // namespace svolod::example_city::detail
