// The plan of the example city: a grid of blocks on both sides of a main street that runs along
// -z from the camera, cross streets between the rows, lots and their buildings, street props per
// block side, parked and moving cars, and the monument in the first intersection.
//
// Metres, +Y up. Block j's row spans z in [-j * 66 - 56, -j * 66]; the camera stands in the main
// street beside the last metres of row 0, so row 0 is behind and beside it (off-screen: it
// shadows the street under the low sun from behind-left, and the windowless white wall on its
// right side, lit by that sun, bounces light into the view), and the blocks further down the
// street get smaller and smaller on screen.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "example_city_internal.h"

namespace svolod::example_city::detail {
namespace {

constexpr double kBlockX = 40, kBlockZ = 56;  // block size, sidewalks included
constexpr double kSidewalk = 4, kSlabHeight = 0.15;
constexpr double kMainRoad = 14, kRoad = 10;
constexpr const char* kSideName[4] = {"south", "east", "north", "west"};  // +z, +x, -z, -x
constexpr Vec3d kSideNormal[4] = {{0, 0, 1}, {1, 0, 0}, {0, 0, -1}, {-1, 0, 0}};

double SideLength(int side) {
  return side % 2 == 0 ? kBlockX : kBlockZ;
}

// A point of block-local space: `t` metres along the block's edge on `side` (walked in the order
// of the building facades: +z edge west to east, +x edge south to north, ...), `inset` metres
// inside the edge (negative: out on the road).
Vec3d AlongSide(int side, double t, double inset, double y) {
  const double hx = 0.5 * kBlockX, hz = 0.5 * kBlockZ;
  switch (side) {
    case 0:
      return {-hx + t, y, hz - inset};
    case 1:
      return {hx - inset, y, hz - t};
    case 2:
      return {hx - t, y, -hz + inset};
    default:
      return {-hx + inset, y, -hz + t};
  }
}

// Yaw that turns a prop's local -x (the street light's arm) towards the side's street.
constexpr double kArmYaw[4] = {90, 180, 270, 0};
// Yaw that turns local -z (a bench's front, a car's front) towards the side's street.
constexpr double kFrontYaw[4] = {180, 270, 0, 90};

double Round(double x) {
  return std::round(x * 1000) / 1000;
}

Node Instance(std::string name, std::string mesh, const Vec3d& at, double yaw = 0) {
  Node node;
  node.name = std::move(name);
  node.mesh = std::move(mesh);
  node.translate = {Round(at[0]), Round(at[1]), Round(at[2])};
  node.yaw_degrees = Round(yaw);
  return node;
}

Node Group(std::string name, const Vec3d& at = {0, 0, 0}) {
  return Instance(std::move(name), "", at);
}

constexpr const char* kCarKind[3] = {"sedan", "hatchback", "van"};
constexpr const char* kPaint[6] = {"red", "blue", "white", "black", "silver", "yellow"};

class Planner {
 public:
  Planner(int blocks_x, int blocks_z, std::uint64_t seed)
      : blocks_x_(blocks_x), blocks_z_(blocks_z), seed_(seed), main_(blocks_x / 2) {}

  City Run() {
    city_.root = Group("city");
    AddSharedAssets();
    for (int j = 0; j < blocks_z_; ++j)
      for (int i = 0; i < blocks_x_; ++i) city_.root.children.push_back(Block(i, j));
    city_.root.children.push_back(Traffic());
    city_.root.children.push_back(Monument());
    city_.root.children.push_back(Streets());
    // Cars last: only the (kind, paint) pairs the city uses become mesh entries.
    for (int kind = 0; kind < 3; ++kind)
      for (int paint = 0; paint < 6; ++paint)
        if (car_used_[kind][paint]) AddCarMesh(kind, paint);
    // The camera: eye height, 10 m before the monument in the first intersection, right lane,
    // looking down the main street and slightly up so the far blocks sit mid-frame.
    city_.eye = {2.5, 1.7, Round(IntersectionZ(0) + 10)};
    city_.target = {0.0, 6.1, Round(IntersectionZ(0) - 90)};  // 2.5 degrees up
    return std::move(city_);
  }

 private:
  // x of block column i's west edge: columns [0, main_) lie west of the main street.
  double BlockWest(int i) const {
    if (i >= main_) return 0.5 * kMainRoad + (i - main_) * (kBlockX + kRoad);
    return -0.5 * kMainRoad - (main_ - i) * kBlockX - (main_ - 1 - i) * kRoad;
  }
  static double BlockNorth(int j) { return -j * (kBlockZ + kRoad) - kBlockZ; }
  static double IntersectionZ(int q) { return BlockNorth(q) - 0.5 * kRoad; }
  // Which side of block column i faces the main street (-1: none).
  int MainStreetSide(int i) const { return i == main_ - 1 ? 1 : i == main_ ? 3 : -1; }

  void AddFile(const std::string& path, const std::string& text) {
    OutputFile file{path, std::vector<std::byte>(text.size())};
    for (std::size_t k = 0; k < text.size(); ++k) file.bytes[k] = static_cast<std::byte>(text[k]);
    city_.files.push_back(std::move(file));
  }

  // Writes the cage and registers a mesh entry whose "materials" map covers exactly the cage's
  // materials, looked up in `map` (a mesh-file material missing from it is a generator bug).
  void AddMesh(const std::string& name, const std::string& file, const Cage& cage, int subdiv,
               const std::vector<std::pair<std::string, std::string>>& map) {
    MeshAsset mesh;
    mesh.name = name;
    mesh.path = "meshes/" + file + ".obj";
    mesh.subdiv = subdiv;
    for (const std::string& material : cage.materials()) {
      const auto found = std::find_if(map.begin(), map.end(),
                                      [&](const auto& entry) { return entry.first == material; });
      if (found == map.end()) throw std::logic_error("example city: no material for " + material);
      mesh.materials.push_back(*found);
    }
    if (mesh.materials.size() == 1) mesh.material = mesh.materials[0].second, mesh.materials = {};
    city_.meshes.push_back(std::move(mesh));
    AddFile("meshes/" + file + ".obj",
            cage.ToObj("svolod example city: " + file + " (seed " + std::to_string(seed_) +
                       ", subdiv " + std::to_string(subdiv) + ")"));
  }

  void AddSharedAssets() {
    for (int kind = 0; kind < 3; ++kind)
      AddFile(
          std::string("meshes/car_") + kCarKind[kind] + ".obj",
          MakeCar(static_cast<CarKind>(kind))
              .ToObj(std::string("svolod example city: car_") + kCarKind[kind] + " (subdiv 3)"));
    AddMesh("street_light_pole", "street_light_pole", MakeStreetLightPole(), 2,
            {{"pole", "pole_paint"}});
    AddMesh("lamp_head", "lamp_head", MakeLampHead(), 1, {{"lamp", "lamp"}});
    for (int variant = 0; variant < 3; ++variant)
      AddMesh("tree_" + std::to_string(variant), "tree_" + std::to_string(variant),
              MakeTree(HashSeed(seed_, 100, static_cast<std::uint64_t>(variant))), 3,
              {{"bark", "bark"}, {"leaves", "leaves"}});
    AddMesh("bench", "bench", MakeBench(), 1, {{"metal", "pole_paint"}, {"wood", "bench_wood"}});
    AddMesh("sidewalk", "sidewalk", MakeSlab(kBlockX, kBlockZ, kSlabHeight), 0,
            {{"slab", "sidewalk"}});
    AddMesh("lawn", "lawn",
            MakeSlab(kBlockX - 2 * kSidewalk, kBlockZ - 2 * kSidewalk, kSlabHeight + 0.15), 0,
            {{"slab", "grass"}});
  }

  void AddCarMesh(int kind, int paint) {
    MeshAsset mesh;
    mesh.name = std::string("car_") + kCarKind[kind] + "_" + kPaint[paint];
    mesh.path = std::string("meshes/car_") + kCarKind[kind] + ".obj";
    mesh.subdiv = 3;
    mesh.materials = {{"paint", std::string("paint_") + kPaint[paint]},
                      {"glass", "car_glass"},
                      {"underbody", "rubber"},
                      {"headlight", "headlight"},
                      {"taillight", "taillight"},
                      {"tyre", "rubber"},
                      {"hubcap", "chrome"}};
    city_.meshes.push_back(std::move(mesh));
  }

  // A random car instance; `yaw` turns its front (local -z).
  Node Car(Rng& rng, const Vec3d& at, double yaw) {
    const double pick = rng.Uniform();
    const int kind = pick < 0.5 ? 0 : pick < 0.8 ? 1 : 2;
    const int paint = rng.Int(0, 5);
    car_used_[kind][paint] = true;
    return Instance("car_" + std::to_string(cars_++),
                    std::string("car_") + kCarKind[kind] + "_" + kPaint[paint], at, yaw);
  }

  Node Block(int i, int j) {
    Rng rng(HashSeed(seed_, 1, static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(j)));
    const std::string id = std::to_string(i) + "_" + std::to_string(j);
    Node block =
        Group("block_" + id, {BlockWest(i) + 0.5 * kBlockX, 0, BlockNorth(j) + 0.5 * kBlockZ});
    block.children.push_back(Instance("sidewalk", "sidewalk", {0, 0, 0}));
    const int main_side = MainStreetSide(i);
    const bool park = j >= 2 && main_side < 0 && rng.Chance(0.15);
    if (park)
      AddPark(block, rng);
    else
      AddBuildings(block, rng, i, j, id);
    for (int side = 0; side < 4; ++side)
      block.children.push_back(StreetSide(rng, side, side == main_side));
    return block;
  }

  void AddPark(Node& block, Rng& rng) {
    block.children.push_back(Instance("lawn", "lawn", {0, 0, 0}));
    int trees = 0, benches = 0;
    for (double x = -12; x <= 12; x += 8)
      for (double z = -18; z <= 18; z += 9) {
        const Vec3d at{x + rng.Uniform(-2, 2), kSlabHeight + 0.15, z + rng.Uniform(-2, 2)};
        if (rng.Chance(0.75))
          block.children.push_back(Instance("tree_" + std::to_string(trees++),
                                            "tree_" + std::to_string(rng.Int(0, 2)), at,
                                            rng.Uniform(0, 360)));
        else
          block.children.push_back(
              Instance("bench_" + std::to_string(benches++), "bench", at, rng.Uniform(0, 360)));
      }
  }

  void AddBuildings(Node& block, Rng& rng, int i, int j, const std::string& id) {
    const double inner_x = kBlockX - 2 * kSidewalk, inner_z = kBlockZ - 2 * kSidewalk;
    const int lots_z = rng.Int(2, 4);
    const int main_side = MainStreetSide(i);
    int building = 0;
    for (int lz = 0; lz < lots_z; ++lz) {
      const bool merged = rng.Chance(0.2);  // one wide building over both x lots
      for (int lx = 0; lx < (merged ? 1 : 2); ++lx) {
        BuildingStyle style;
        style.lot_x = merged ? inner_x : 0.5 * inner_x;
        style.lot_z = inner_z / lots_z;
        const double cx = merged ? 0 : (lx == 0 ? -0.25 : 0.25) * inner_x;
        const double cz = 0.5 * inner_z - (lz + 0.5) * style.lot_z;
        style.street_sides = (lz == 0 ? 1u : 0u) | (lz == lots_z - 1 ? 4u : 0u) |
                             (merged || lx == 1 ? 2u : 0u) | (merged || lx == 0 ? 8u : 0u);
        const bool faces_main = main_side >= 0 && (style.street_sides & (1u << main_side)) != 0;
        // Taller along the main street, where the canyon is; lower on the outskirts.
        style.min_floors = faces_main ? 5 : 3;
        style.max_floors = faces_main ? 16 : 10;
        if (j == 0 && faces_main && lz == lots_z - 1) {
          if (main_side == 3) {  // right of the camera: the sunlit, windowless bounce wall
            style.blank_side = 3;
            style.min_floors = 9, style.max_floors = 13;
          } else {  // left of the camera: low, so that the sun reaches the bounce wall
            style.min_floors = 3, style.max_floors = 4;
          }
        } else if (j == 0 && faces_main) {  // behind the camera: tall, long shadows forward
          style.min_floors = 9, style.max_floors = 15;
        }
        const std::string name = "building_" + id + "_" + std::to_string(building);
        const Cage cage = MakeBuilding(HashSeed(seed_, 2, static_cast<std::uint64_t>(i * 1000 + j),
                                                static_cast<std::uint64_t>(building)),
                                       style);
        const char* walls[5] = {"brick_red", "brick_brown", "concrete", "plaster_cream",
                                "stone_grey"};
        const char* trims[2] = {"trim_light", "trim_dark"};
        const char* awnings[3] = {"awning_red", "awning_green", "awning_blue"};
        const std::string wall = walls[rng.Int(0, 4)], trim = trims[rng.Int(0, 1)];
        AddMesh(name, name, cage, 1,
                {{"wall", wall},
                 {"reveal", rng.Chance(0.5) ? trim : wall},
                 {"window", "window_glass"},
                 {"shopfront", "shop_glass"},
                 {"door", "door_wood"},
                 {"trim", trim},
                 {"roof", "roof_tar"},
                 {"metal", "metal_grey"},
                 {"awning", awnings[rng.Int(0, 2)]},
                 {"tank", "tank_wood"},
                 {"blank", "white_paint"}});
        block.children.push_back(
            Instance("building_" + std::to_string(building++), name, {cx, 0, cz}));
      }
    }
  }

  // The props of one block side: street lights, trees and benches on the sidewalk, and cars
  // parked along the curb (densely on the main street, sparsely on the cross streets).
  Node StreetSide(Rng& rng, int side, bool main_street) {
    Node group = Group("street_" + std::string(kSideName[side]));
    const double length = SideLength(side);
    const int lights = std::max(1, static_cast<int>(std::lround(length / 18)));
    int trees = 0, benches = 0;
    for (int k = 0; k < lights; ++k) {
      const double t = (k + 0.5) * length / lights;
      Node light = Group("light_" + std::to_string(k), AlongSide(side, t, 0.6, kSlabHeight));
      light.yaw_degrees = kArmYaw[side];
      // Thin poles suffer most from minification (the paper's power poles): a finer lambda.
      light.lambda = 0.5;
      light.children.push_back(Instance("pole", "street_light_pole", {0, 0, 0}));
      light.children.push_back(Instance("lamp", "lamp_head", {0, 0, 0}));
      group.children.push_back(std::move(light));
      if (k + 1 < lights && (main_street || rng.Chance(0.2))) {
        const double between = (k + 1.0) * length / lights;
        group.children.push_back(
            Instance("tree_" + std::to_string(trees++), "tree_" + std::to_string(rng.Int(0, 2)),
                     AlongSide(side, between, 1.6, kSlabHeight), rng.Uniform(0, 360)));
        if (main_street && rng.Chance(0.5))
          group.children.push_back(Instance("bench_" + std::to_string(benches++), "bench",
                                            AlongSide(side, between + 3, 3.0, kSlabHeight),
                                            kFrontYaw[side]));
      }
    }
    const double occupancy = main_street ? 0.5 : 0.06;
    for (double t = 4; t + 4 <= length; t += 6.2)
      if (rng.Chance(occupancy))
        group.children.push_back(Car(rng, AlongSide(side, t + 1, -1.2, 0),
                                     kFrontYaw[side] - 90 + rng.Uniform(-1.5, 1.5)));
    return group;
  }

  // Moving cars in the main street's two lanes: northbound (-z) on the right, southbound on the
  // left; some behind the camera, none in the monument's intersection.
  Node Traffic() {
    Node group = Group("traffic");
    Rng rng(HashSeed(seed_, 3));
    const double north_end = BlockNorth(blocks_z_ - 1);
    for (int lane = 0; lane < 2; ++lane)
      for (double z = -2 - rng.Uniform(0, 10); z > north_end; z -= rng.Uniform(12, 32)) {
        const bool near_camera = z > IntersectionZ(0) + 4 && z < IntersectionZ(0) + 16;
        const bool in_monument_crossing = std::abs(z - IntersectionZ(0)) < 0.5 * kRoad + 2.5;
        if (near_camera || in_monument_crossing) continue;
        group.children.push_back(Car(rng, {lane == 0 ? 2.25 : -2.25, 0, z}, lane == 0 ? 0 : 180));
      }
    return group;
  }

  Node Monument() {
    Node group = Group("monument", {-0.5, 0, IntersectionZ(0)});
    AddMesh("plinth", "plinth", MakePlinth(), 2, {{"stone", "plinth_stone"}});
    AddMesh("monument_rock", "monument_rock", MakeMonumentRock(HashSeed(seed_, 4)), 6,
            {{"rock", "rock"}});
    MeshAsset& rock = city_.meshes.back();
    rock.displace_map = "textures/monument_height.png";
    rock.displace_scale = 0.3, rock.displace_bias = -0.15;  // +-15 cm of weathering
    std::vector<std::byte> png = MakeHeightMapPng(HashSeed(seed_, 5), 512);
    city_.files.push_back({rock.displace_map, std::move(png)});
    group.children.push_back(Instance("plinth", "plinth", {0, 0, 0}));
    group.children.push_back(Instance("rock", "monument_rock", {0, 0.68, 0}, 20));
    return group;
  }

  // The ground (asphalt to the horizon) and the road markings.
  Node Streets() {
    Node group = Group("streets");
    const double west = BlockWest(0), east = BlockWest(blocks_x_ - 1) + kBlockX;
    const double north = BlockNorth(blocks_z_ - 1), south = 0;
    const double margin = 400;
    city_.ground_size = {east - west + 2 * margin, 0, south - north + 2 * margin};
    AddMesh("ground", "ground", MakePlane(city_.ground_size[0], city_.ground_size[2], 0), 0,
            {{"ground", "asphalt"}});
    group.children.push_back(
        Instance("ground", "ground", {0.5 * (west + east), 0, 0.5 * (north + south)}));
    AddMesh("road_markings", "road_markings", Markings(), 0, {{"paint", "road_paint"}});
    group.children.push_back(Instance("road_markings", "road_markings", {0, 0, 0}));
    return group;
  }

  // Centre lines and parking-lane lines of the main street (broken at intersections) and zebra
  // crossings before and after each intersection: flat quads 1 cm above the road.
  Cage Markings() {
    Cage cage;
    cage.UseMaterial("paint");
    const auto stripe = [&](double x0, double x1, double z0, double z1) {
      std::vector<std::uint32_t> quad;
      for (auto [x, z] : {std::pair{x0, z0}, {x1, z0}, {x1, z1}, {x0, z1}})
        quad.push_back(cage.AddVertex({x, 0.01, z}));
      cage.AddFaceFacing(quad, {0, 1, 0});
    };
    for (int j = 0; j < blocks_z_; ++j) {
      const double z0 = BlockNorth(j), z1 = z0 + kBlockZ;
      for (double x : {-0.2, 0.1}) stripe(x, x + 0.1, z0 + 4, z1 - 4);  // double centre line
      for (double x : {-4.6, 4.5})
        for (double z = z0 + 4; z + 3 <= z1 - 4; z += 6) stripe(x, x + 0.1, z, z + 3);
      for (double start : {z0 + 0.5, z1 - 3.5})
        for (double x = -0.5 * kMainRoad + 0.5; x + 0.5 <= 0.5 * kMainRoad; x += 1)
          stripe(x, x + 0.5, start, start + 3);
    }
    return cage;
  }

  City city_;
  int blocks_x_, blocks_z_;
  std::uint64_t seed_;
  int main_;  // block columns west of the main street
  int cars_ = 0;
  bool car_used_[3][6] = {};
};

}  // namespace

City BuildCity(int blocks_x, int blocks_z, std::uint64_t seed) {
  if (blocks_x < 1 || blocks_z < 1 || blocks_x > 64 || blocks_z > 64)
    throw std::invalid_argument("example city: blocks_x and blocks_z must be in [1, 64]");
  return Planner(blocks_x, blocks_z, seed).Run();
}

}  // namespace svolod::example_city::detail
