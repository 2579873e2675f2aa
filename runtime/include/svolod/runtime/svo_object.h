// The runtime's handle on one baked .svo file: memory-mapped, zero copy, validated on open. The
// implementation is hidden so that renderers embedding it see a small, stable API.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>

#include "svolod/format/records.h"

namespace svolod::runtime {

struct Bounds {
  std::array<float, 3> min{}, max{};
};

// What a point query finds: the voxel containing the point and its decoded attributes.
struct VoxelQuery {
  std::uint64_t node = 0;               // global breadth-first index (SPEC.md, Indexing)
  std::array<std::uint32_t, 3> cell{};  // integer voxel coordinates at the finest level
  std::array<float, 3> n_geom{};        // mean geometric normal
  float plane_near = 0, plane_far = 0;  // contour slab, signed distances from the voxel centre
  bool inside_slab = false;             // the point lies between the contour planes
  std::uint16_t brdf_index = 0;
};

struct Ray {
  std::array<float, 3> origin{}, direction{};  // direction of unit length for footprint LOD
  float tmin = 0, tmax = 1e30f;
  // Ray cone (beyond the paper): footprint width at distance t is width + t * spread. Traversal
  // stops at the first node no wider than the cone's radius (half the footprint) where the ray
  // enters it and uses that level's filtered attributes (files with inner attributes).
  // spread = width = 0 descends to the voxels, as do a negative or non-finite width or spread.
  float width = 0, spread = 0;
  // A ray spawned at a surface point (a bounce or shadow ray leaving an SVO hit): it does not hit
  // the slabs of the nodes next to its origin (the node's box grown by its size on every side)
  // whose contour layer d_near <= n . (origin - c) <= d_far contains the origin. It starts
  // within their thickness, on the surface they bound: the slabs are conservative, thicker than
  // that surface, and without this a grazing ray leaving a voxel hits its neighbour's slab at
  // once (the self-shadowing by nearby voxels of the paper's Section 5.1).
  bool leaves_surface = false;
};

// The nearest intersection of a ray with the voxels' slabs (each voxel's box clipped by its two
// contour planes, the paper's Section 5.1).
struct RayHit {
  float t = 0;
  std::uint64_t node = 0;         // the node's global index (a voxel, or an inner node for LOD)
  std::uint32_t level = 0;        // its level (depth for a voxel)
  float node_size = 0;            // its cube's edge length (object units)
  float exit_offset = 0;          // along n_geom, from the hit point to the slab's far plane
  std::array<float, 3> n_geom{};  // the node's mean geometric normal
  std::uint16_t brdf_index = 0;   // its BRDF entry (Intersect's hits; Occluded's leave it 0)
};

class SvoObject {
 public:
  // Throws svolod::format::FormatError or IoError, naming the file.
  static std::unique_ptr<SvoObject> Open(const std::filesystem::path& path);
  ~SvoObject();
  SvoObject(const SvoObject&) = delete;
  SvoObject& operator=(const SvoObject&) = delete;

  Bounds bounds() const;
  float root_size() const;
  std::uint64_t file_bytes() const;
  // The BRDF table's bytes: what the paper's Table 2 counts as material memory (the rest of the
  // file is geometry: nodes, contour planes, normal distributions).
  std::uint64_t material_bytes() const;
  std::uint32_t vres() const;
  std::uint64_t voxel_count() const;

  // Descends from the root to the voxel containing `p` (object space). nullopt when p is outside
  // the root cube or in empty space, and when a link of an unverified file is corrupt.
  std::optional<VoxelQuery> Locate(const std::array<float, 3>& p) const;

  // Front-to-back traversal to the nearest voxel slab the ray meets in [tmin, tmax]: children in
  // order of entry, the search ending once every pending node starts beyond the best hit (boxes
  // entered at the same t, in a shared face or along an edge, may hold the nearer slab later).
  std::optional<RayHit> Intersect(const Ray& ray) const;
  // Whether anything is hit in [tmin, tmax]: stops at the first hit (shadow rays).
  bool Occluded(const Ray& ray) const;
  // Packets and streams (a renderer's coherent rays, Embree's N-wide callbacks): the answers of
  // the single-ray calls, ray by ray, out[i] for rays[i]. Throws std::invalid_argument when the
  // spans' sizes differ.
  void Intersect(std::span<const Ray> rays, std::span<std::optional<RayHit>> out) const;
  void Occluded(std::span<const Ray> rays, std::span<bool> out) const;

  // The object as subtrees, for a BVH over them (RenderScene's Embree user primitives): the
  // nodes of one level, at most a few hundred, each box clipped to bounds(). The BVH, not the
  // octree's top levels, then turns away the rays that pass the object, and those that pass a
  // subtree. The nearest of IntersectSubtree's hits over the subtrees a ray crosses is
  // Intersect's hit (up to the last bit of t where the descent's spans and a subtree's box
  // round differently): a ray whose footprint stops above the subtrees' level tests that
  // ancestor's slab, as the descent from the root does. Occluded likewise.
  std::size_t subtree_count() const;
  Bounds subtree_bounds(std::size_t subtree) const;
  std::optional<RayHit> IntersectSubtree(std::size_t subtree, const Ray& ray) const;
  bool OccludedSubtree(std::size_t subtree, const Ray& ray) const;

  // What shading needs at a hit node: the filtered Disney parameters (format/SPEC.md, BRDF; the
  // three unstored ones take their defaults) and the normal distribution's parameters.
  struct Shading {
    format::DisneyParams brdf;
    format::Distribution distribution;
    std::array<float, 6> normal_params;
  };
  // At an Intersect hit: its node's normal record and its BRDF entry (the index the slab test
  // read, so the geometry record is not decoded again).
  std::optional<Shading> ShadingAt(const RayHit& hit) const;
  bool has_inner_attributes() const;

 private:
  struct Impl;
  explicit SvoObject(std::unique_ptr<Impl> impl);
  static constexpr std::size_t kWholeTree = SIZE_MAX;
  std::optional<RayHit> Traverse(const Ray& ray, bool any_hit,
                                 std::size_t subtree = kWholeTree) const;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svolod::runtime
