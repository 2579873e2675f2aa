// Filtering samples into the sparse voxel octree, the paper's Sections 5.1-5.3 and 6: samples are
// binned into voxels by Morton code; each voxel (and, bottom-up, each inner node) gets the mean
// geometric normal, two contour planes along it that bound its samples, the averaged Disney
// parameters and a distribution of its shading normals. BRDF sets are quantized and clustered
// into the 16-bit-indexed table.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "svolod/baker/sample.h"
#include "svolod/format/topology.h"
#include "svolod/format/writer.h"

namespace svolod::baker {

class TextureCache;

struct SvoBuildOptions {
  std::uint32_t depth = 8;  // vres = 2^depth
  Vec3f root_min{0, 0, 0};
  float root_size = 1;
  Vec3f bbox_min{0, 0, 0}, bbox_max{0, 0, 0};
  format::Distribution distribution = format::Distribution::kVmf;
  bool contours = true;  // false: slabs span whole voxels (the paper's Figure 2, middle)
  // With contours: one plane per node instead of two, at the samples' mean offset along n_geom
  // (a zero-thickness slab: the plane-only approximation the stability suite holds the two
  // contour planes against).
  bool single_plane = false;
  float sample_spacing = 0;  // SampleSet::sample_spacing, widens slabs by each sample's patch
  // Samples closer than slab_dilation * sample_spacing to a neighbouring occupied voxel also
  // bound that voxel's slab, so neighbouring slabs overlap at their common face (watertight).
  float slab_dilation = 0.5f;
  // The filter's wide sort keys whatever the bake's size. Bakes finer than vres 1024 or of more
  // than 2^28 samples need them; the octree is the same either way (tests/test_svo_build.cpp).
  bool wide_keys = false;
};

// How far clustering moved BRDF parameters from the file's own precision (in parameter units,
// [0, 1]).
struct BrdfClusterReport {
  std::size_t distinct_sets = 0;  // distinct quantized parameter sets before clustering
  std::size_t entries = 0;        // entries in the table
  int bits = 8;                   // per-parameter precision the clustering grid kept
  double rms_error = 0;           // over all nodes and the ten stored parameters
  double max_error = 0;
};

struct BuiltSvo {
  SvoBuildOptions options;
  format::Topology topology;
  std::vector<format::GeometryRecord> geometry, inner_geometry;
  std::vector<format::NormalParams> normals, inner_normals;
  std::vector<format::DisneyParams> brdf;
  // One code per node (format/SPEC.md, COVERAGE), or empty: every node fully covered, or so
  // nearly that the section is left out.
  std::vector<std::uint8_t> coverage;
  std::uint64_t partly_covered = 0;  // nodes measured below full coverage, written or not
  BrdfClusterReport clustering;
  std::uint64_t samples = 0;

  // A view for format::WriteSvo; `metadata_json` must outlive it.
  format::SvoContents contents(std::string_view metadata_json) const;
};

// `materials` are the mesh's (SurfaceSample::material indexes them); textures may be null.
// first_hits (SampleSet::first_hits, from the same sampling) gives each node its coverage; null
// or empty leaves every node fully covered.
BuiltSvo BuildSvo(const std::vector<SurfaceSample>& samples, const std::vector<Material>& materials,
                  TextureCache* textures, const SvoBuildOptions& options,
                  const FirstHits* first_hits = nullptr);

// A parameter set as the file stores it (format/SPEC.md, BRDF): 15 bytes rather than the 40 of
// DisneyParams. The filter holds one per node at its peak, and sets alike in the file are alike
// here.
using EncodedBrdf = std::array<std::byte, format::kBrdfEntrySize>;
EncodedBrdf EncodeBrdfSet(const format::DisneyParams& params);

// The 16-bit index caps the table (format/SPEC.md, BRDF): merges parameter sets on a grid that
// coarsens one bit at a time until at most max_entries cells are occupied; each entry is the mean
// of its members. node_sets: one set per node; returns the index of each node's entry.
std::vector<std::uint16_t> ClusterBrdfSets(const std::vector<EncodedBrdf>& node_sets,
                                           std::size_t max_entries,
                                           std::vector<format::DisneyParams>* table,
                                           BrdfClusterReport* report);

}  // namespace svolod::baker
