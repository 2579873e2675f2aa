// Coverage (format/SPEC.md, COVERAGE): thin content lets through what it does not cover, closed
// solids stay opaque, and the file keeps what the baker measured.
#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include <cmath>
#include <random>

#include "support/figures.h"
#include "support/file_bytes.h"
#include "support/shapes.h"
#include "svolod/baker/build_svo.h"
#include "svolod/baker/mesh_components.h"
#include "svolod/baker/sample.h"
#include "svolod/format/error.h"
#include "svolod/format/reader.h"
#include "svolod/format/records.h"
#include "svolod/runtime/svo_object.h"
#include "svolod/tools/shapes.h"

namespace svolod {
namespace {

using baker::kComponentIdMask;
using baker::kOpenComponentBit;
using baker::TriangleMesh;

bool Closed(std::uint32_t component) {
  return !(component & kOpenComponentBit);
}

TEST(MeshComponents, ABoxIsOneClosedComponentEvenAsATriangleSoup) {
  const TriangleMesh box = test_support::Box({0, 0, 0}, {1, 1, 1});
  const auto ids = baker::MeshComponents(box);
  ASSERT_EQ(ids.size(), 12u);
  EXPECT_TRUE(Closed(ids[0]));
  for (const auto id : ids) EXPECT_EQ(id, ids[0]);
  // Every triangle with vertices of its own, as an importer splitting at seams leaves it.
  TriangleMesh soup;
  soup.materials = box.materials;
  for (const auto& t : box.triangles) {
    const auto first = static_cast<std::uint32_t>(soup.positions.size());
    for (const auto v : t) soup.positions.push_back(box.positions[v]);
    soup.triangles.push_back({first, first + 1, first + 2});
  }
  const auto soup_ids = baker::MeshComponents(soup);
  for (const auto id : soup_ids) EXPECT_EQ(id, soup_ids[0]);
  EXPECT_TRUE(Closed(soup_ids[0]));
}

TEST(MeshComponents, AnOpenBoxIsOpenAndTwoBoxesAreTwoComponents) {
  TriangleMesh open = test_support::Box({0, 0, 0}, {1, 1, 1});
  open.triangles.pop_back();  // half of one face gone
  for (const auto id : baker::MeshComponents(open)) EXPECT_FALSE(Closed(id));
  TriangleMesh two = test_support::Box({0, 0, 0}, {1, 1, 1});
  tools::Append(two, test_support::Box({2, 0, 0}, {3, 1, 1}));
  const auto ids = baker::MeshComponents(two);
  EXPECT_TRUE(Closed(ids[0]));
  EXPECT_TRUE(Closed(ids[12]));
  EXPECT_NE(ids[0] & kComponentIdMask, ids[12] & kComponentIdMask);
  // A sphere's seam and poles repeat positions, some only to rounding; welded, it is closed.
  const auto sphere = baker::MeshComponents(test_support::UvSphere(1, 12, 24));
  for (const auto id : sphere) EXPECT_EQ(id, sphere[0]);
  EXPECT_TRUE(Closed(sphere[0]));
}

// A grille of thin closed bars along x in the plane z ~ 0.03: bar width and depth a quarter of a
// voxel (vres 32 over [-1, 1]), 1.37 voxels apart, so that bars fall anywhere in their voxels.
constexpr float kVoxel = 2.0f / 32;
constexpr float kBarWidth = 0.25f * kVoxel;
constexpr float kBarSpacing = 1.37f * kVoxel;
constexpr float kGrilleZ = 0.5f * kVoxel;

TriangleMesh Grille() {
  TriangleMesh grille;
  grille.materials.resize(1);
  for (float y = -0.8f; y <= 0.8f; y += kBarSpacing)
    tools::Append(grille, test_support::Box({-0.8f, y, kGrilleZ - 0.5f * kBarWidth},
                                            {0.8f, y + kBarWidth, kGrilleZ + 0.5f * kBarWidth}));
  return grille;
}

// The fraction of rays down -z (slightly tilted, from above the grille's middle) that hit, with a
// footprint of `width` at the grille, and the exact fraction of the bars.
struct SeeThrough {
  double svo = 0, exact = 0;
};
SeeThrough MeasureSeeThrough(const runtime::SvoObject& svo, float width) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> along(-0.5f, 0.5f), tilt(-0.05f, 0.05f);
  int hits = 0, covered = 0;
  constexpr int kRays = 20000;
  for (int k = 0; k < kRays; ++k) {
    runtime::Ray ray;
    const float x = along(rng), y = along(rng), dx = tilt(rng), dy = tilt(rng);
    const float norm = std::sqrt(1 + dx * dx + dy * dy);
    ray.origin = {x, y, 1};
    ray.direction = {dx / norm, dy / norm, -1 / norm};
    ray.width = width;
    hits += svo.Intersect(ray).has_value();
    // Where the ray crosses the bars' mid-plane.
    const float t = (1 - kGrilleZ) * norm;
    const float y_at = y + ray.direction[1] * t;
    const float offset = std::fmod(y_at + 0.8f + 10 * kBarSpacing, kBarSpacing);
    covered += offset < kBarWidth;
  }
  return {static_cast<double>(hits) / kRays, static_cast<double>(covered) / kRays};
}

TEST(Coverage, AGrilleOfThinBarsLetsThroughWhatItDoesNotCover) {
  const test_support::TempDir dir;
  const auto path = test_support::BakeTriangleMesh(Grille(), 5, -1, 2, dir.path() / "grille.svo");
  const format::SvoFile file = format::SvoFile::Open(path);
  file.Verify();
  ASSERT_TRUE(file.header().has_coverage());
  const auto svo = runtime::SvoObject::Open(path);
  const SeeThrough voxels = MeasureSeeThrough(*svo, 0);
  test_support::RecordFigure("grille_hit_fraction_voxels", voxels.svo);
  test_support::RecordFigure("grille_hit_fraction_exact", voxels.exact);
  // Opaque voxels would stop at least the 1 / 1.37 of the rays whose column holds a bar.
  EXPECT_NEAR(voxels.svo, voxels.exact, 0.06) << "exact " << voxels.exact;
  // Stopped at nodes 2 and 4 voxels wide (inner coverage from the children's).
  for (const float width : {4 * kVoxel, 8 * kVoxel}) {
    const SeeThrough coarse = MeasureSeeThrough(*svo, width);
    test_support::RecordFigure(test_support::FigureKey("grille_hit_fraction_width", width),
                               coarse.svo);
    EXPECT_NEAR(coarse.svo, coarse.exact, 0.1) << "width " << width;
  }
}

// Coverage is part of the bake's bytes, which are the same on any thread count.
TEST(Coverage, SameBytesOnOneAndTwoThreads) {
  const test_support::TempDir dir;
  auto bake = [&](int threads) {
    oneapi::tbb::global_control c(oneapi::tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
    const auto path = dir.path() / ("grille" + std::to_string(threads) + ".svo");
    return test_support::ReadFile(test_support::BakeTriangleMesh(Grille(), 5, -1, 2, path));
  };
  const auto one = bake(1);
  EXPECT_TRUE(format::SvoFile::FromBytes(one, "one").header().has_coverage());
  EXPECT_EQ(one, bake(2));
}

// The flag and the section come together: a file with one and not the other is refused, naming
// the section, and a section one byte short is refused by its size.
TEST(Coverage, TheFlagAndTheSectionAreCheckedTogether) {
  const test_support::TempDir dir;
  const test_support::Bytes file = test_support::ReadFile(
      test_support::BakeTriangleMesh(Grille(), 5, -1, 2, dir.path() / "grille.svo"));
  auto why = [](const test_support::Bytes& bytes) -> std::string {
    try {
      format::SvoFile::FromBytes(bytes, "edited.svo").Verify();
    } catch (const format::FormatError& e) {
      return e.what();
    }
    return "";
  };
  ASSERT_EQ(why(file), "");
  test_support::Bytes unflagged = file;
  const std::uint32_t flags = format::LoadU32(unflagged.data() + format::header_offset::kFlags);
  format::StoreU32(unflagged.data() + format::header_offset::kFlags,
                   flags & ~format::kFlagCoverage);
  test_support::ResealHeader(unflagged);
  EXPECT_NE(why(unflagged).find("coverage section its flags do not announce"), std::string::npos)
      << why(unflagged);
  test_support::Bytes short_section = file;
  const std::size_t entry =
      test_support::SectionEntry(short_section, format::SectionKind::kCoverage);
  ASSERT_NE(entry, 0u);
  const std::uint64_t size =
      format::LoadU64(short_section.data() + entry + format::section_entry_offset::kSize);
  format::StoreU64(short_section.data() + entry + format::section_entry_offset::kSize, size - 1);
  test_support::Reseal(short_section);
  EXPECT_NE(why(short_section).find("coverage section is"), std::string::npos)
      << why(short_section);
}

TEST(Coverage, ClosedSolidsAndFullSheetsAreFullyCovered) {
  const test_support::TempDir dir;
  // Thicker than a voxel: the rays that enter them say the solid goes on behind, so no node is
  // partly covered, not even the box's edge voxels, which hold a sliver of two faces that few
  // rays hit; and the files have no COVERAGE section.
  for (const std::uint32_t depth : {3u, 4u, 5u})
    for (const auto& [name, mesh] :
         {std::pair{"sphere", test_support::UvSphere(0.7f, 24, 48)},
          std::pair{"box", test_support::Box({-0.6f, -0.35f, -0.8f}, {0.7f, 0.45f, 0.3f})}}) {
      baker::SampleOptions so;
      so.vres = 1u << depth;
      so.root_min = {-1.25f, -1.25f, -1.25f};
      so.root_size = 2.5f;
      const baker::SampleSet set = baker::SampleSixAxes(mesh, so, nullptr);
      baker::SvoBuildOptions bo;
      bo.depth = depth;
      bo.root_min = so.root_min;
      bo.root_size = so.root_size;
      bo.sample_spacing = set.sample_spacing;
      const baker::BuiltSvo svo =
          baker::BuildSvo(set.samples, mesh.materials, nullptr, bo, &set.first_hits);
      EXPECT_EQ(svo.partly_covered, 0u) << name << " at depth " << depth;
      EXPECT_TRUE(svo.coverage.empty()) << name << " at depth " << depth;
    }
  // A row of closed posts, each hiding the next from the axis along the row: the rays that enter
  // a middle post see another post behind it, not its own far side, and go on into it instead.
  TriangleMesh posts;
  posts.materials.resize(1);
  for (int k = 0; k < 6; ++k) {
    const float x = -0.75f + 0.3f * static_cast<float>(k);
    tools::Append(posts, test_support::Box({x, -0.5f, -0.1f}, {x + 0.2f, 0.5f, 0.1f}));
  }
  baker::SampleOptions so;
  so.vres = 32;
  so.root_min = {-1, -1, -1};
  so.root_size = 2;
  const baker::SampleSet set = baker::SampleSixAxes(posts, so, nullptr);
  baker::SvoBuildOptions bo;
  bo.depth = 5;
  bo.root_min = so.root_min;
  bo.root_size = so.root_size;
  bo.sample_spacing = set.sample_spacing;
  EXPECT_EQ(
      baker::BuildSvo(set.samples, posts.materials, nullptr, bo, &set.first_hits).partly_covered,
      0u);
  // An open square across whole voxels (z = 0.03, inside one layer) covers them, and a tilted
  // one (normal (1, 1, 1), so that many voxels hold only a corner of it) lets no ray through,
  // its rims aside: support voxels, which no ray hit, stop nothing.
  TriangleMesh square = test_support::Square();
  for (auto& p : square.positions) p = {0.7f * p[0], 0.7f * p[1], kGrilleZ};
  const auto path = test_support::BakeTriangleMesh(square, 5, -1, 2, dir.path() / "square.svo");
  const format::SvoFile file = format::SvoFile::Open(path);
  const auto svo = runtime::SvoObject::Open(path);
  int full = 0, interior = 0;
  for (float x = -0.6f; x <= 0.6f; x += 0.5f * kVoxel)
    for (float y = -0.6f; y <= 0.6f; y += 0.5f * kVoxel) {
      const auto voxel = svo->Locate({x, y, kGrilleZ});
      ASSERT_TRUE(voxel.has_value());
      ++interior;
      full += file.Coverage(voxel->node) == format::kFullCoverage;
    }
  EXPECT_EQ(full, interior);
  TriangleMesh tilted = test_support::Square();
  const Vec3f u = {0.7071f, -0.7071f, 0}, v = {0.4082f, 0.4082f, -0.8165f};
  const Vec3f normal = {0.5774f, 0.5774f, 0.5774f};
  for (auto& p : tilted.positions) {
    const float a = 0.7f * p[0], b = 0.7f * p[1];
    p = {a * u[0] + b * v[0], a * u[1] + b * v[1], a * u[2] + b * v[2]};
  }
  const auto tilted_svo = runtime::SvoObject::Open(
      test_support::BakeTriangleMesh(tilted, 5, -1, 2, dir.path() / "tilted.svo"));
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> across(-0.6f, 0.6f);
  int hits = 0;
  constexpr int kRays = 20000;
  for (int k = 0; k < kRays; ++k) {
    const float a = across(rng), b = across(rng);
    runtime::Ray ray;
    for (int i = 0; i < 3; ++i) {
      ray.origin[i] = a * u[i] + b * v[i] + 2 * normal[i];
      ray.direction[i] = -normal[i];
    }
    hits += tilted_svo->Intersect(ray).has_value();
  }
  test_support::RecordFigure("tilted_sheet_hit_fraction", static_cast<double>(hits) / kRays);
  EXPECT_GE(hits, kRays - kRays / 500);
}

}  // namespace
}  // namespace svolod
