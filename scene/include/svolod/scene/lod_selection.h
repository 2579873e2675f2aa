// View-dependent LOD selection with aggregation groups, the paper's Section 4. Eq. (1) gives the
// resolution a node's box needs from the camera, Eq. (2) (vres <= lambda * vmax) decides whether
// an SVO may replace it; a recursive two-step algorithm walks the logical hierarchy and, where a
// node fails, a spatial hierarchy over its children to find nearby partners that pass together.
// Plain arrays in, groups out: nothing here knows about meshes, files or Embree.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "svolod/runtime/camera.h"
#include "svolod/scene/resolution.h"

namespace svolod::scene {

// Per-node LOD overrides (SCHEMA.md), inherited by the subtree until a descendant sets its own.
enum class LodMode { kInherit, kAuto, kNever, kAlways };

// The camera as the selection needs it: Eq. (1)'s pinhole (eye, fov, image height) and the
// frustum for the off-screen multiplier.
struct LodView {
  PinholeView pinhole;
  double forward[3] = {0, 0, -1}, right[3] = {1, 0, 0}, up[3] = {0, 1, 0};
  double tan_half_x = 0.5, tan_half_y = 0.5;
};
LodView MakeLodView(const runtime::Camera& camera, int width, int height);

// True when the box lies entirely outside the view frustum (behind the eye or beyond one of the
// four side planes). Conservative: a box that straddles a plane corner may count as inside.
bool OutsideFrustum(const LodView& view, const Box3d& box);

struct LodSettings {
  double lambda = 1;  // the user's LOD tolerance, voxel extent in pixels; 0: all triangles
  double vmax = 256;
  double offscreen_multiplier = 4;  // multiplies lambda for nodes outside the frustum
};

// The logical hierarchy H_log: children and the geometry (items) attached to each node.
struct LodNode {
  std::vector<int> children;
  std::vector<int> items;
  LodMode mode = LodMode::kInherit;
  double lambda = -1;  // < 0: inherit
};

// One piece of geometry: its world box, and whether it may be baked at all (emissive geometry
// may not: an SVO stores no emission).
struct LodItem {
  Box3d box;
  bool bakeable = true;
};

struct LodGroup {
  std::vector<int> items;  // replaced by one SVO
  Box3d box;
  double vres = 0;    // Eq. (1) for the group's box
  double lambda = 0;  // the lambda it was tested with, off-screen multiplier included
  std::uint32_t bake_vres = 1;
  bool offscreen = false;
  bool forced = false;  // lod "always"
  int node = -1;        // the logical node it replaces, or whose children it aggregates
};

struct LodSelection {
  std::vector<LodGroup> groups;
  std::vector<int> triangle_items;  // rendered as they are
};

// Eq. (1) and (2) for one box: fills vres, lambda, offscreen and bake_vres of `group`; returns
// whether it passes.
bool TestGroup(const LodView& view, const LodSettings& settings, double lambda, LodGroup& group);

// The two-step recursive aggregation. A node that passes Eq. (2) (and holds no geometry that
// may not be baked) becomes one group. One that fails is split: its children and its own items
// are put into a spatial hierarchy (median splits along the longest axis) that is walked top-down;
// a spatial node whose elements pass together becomes a group; a single element left over is a
// logical child (recursed into, back in H_log) or an item (a group alone or triangles). Children
// with their own lod mode or lambda are never aggregated with siblings. lambda 0 returns every
// item as triangles.
LodSelection SelectLod(std::span<const LodNode> nodes, std::span<const int> roots,
                       std::span<const LodItem> items, const LodView& view,
                       const LodSettings& settings);

}  // namespace svolod::scene
