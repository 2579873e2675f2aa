// Tessellate: validation, the non-manifold policy, the level, then limit surface, displacement
// and the final clean-up, in that order.
#include "svolod/baker/tessellate.h"

#include <algorithm>
#include <cstdint>
#include <limits>

#include "detail.h"
#include "svolod/baker/error.h"

namespace svolod::baker {

namespace tessellate_detail {

void AppendWarning(std::string* warning, const std::string& note) {
  if (!warning->empty()) *warning += "; ";
  *warning += note;
}

}  // namespace tessellate_detail

namespace {

using namespace tessellate_detail;

// Drops vertices no triangle uses (unreferenced cage vertices would otherwise widen the
// bounding box the bake derives its grid from), keeping the order of the rest.
void DropUnusedVertices(TriangleMesh& mesh) {
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> remap(mesh.positions.size(), kNone);
  for (const auto& t : mesh.triangles)
    for (std::uint32_t v : t) remap[v] = 0;
  std::uint32_t next = 0;
  for (std::uint32_t& r : remap)
    if (r != kNone) r = next++;
  if (next == mesh.positions.size()) return;
  for (std::size_t v = 0; v < remap.size(); ++v)
    if (remap[v] != kNone) {
      mesh.positions[remap[v]] = mesh.positions[v];
      if (!mesh.normals.empty()) mesh.normals[remap[v]] = mesh.normals[v];
    }
  mesh.positions.resize(next);
  if (!mesh.normals.empty()) mesh.normals.resize(next);
  for (auto& t : mesh.triangles)
    for (std::uint32_t& v : t) v = remap[v];
}

}  // namespace

static std::uint64_t PredictTriangles(const CageFaceCounts& cage, bool loop, int level) {
  if (loop) return cage.faces << (2 * level);
  if (level == 0) return cage.corners - 2 * cage.faces;
  // Level 1 turns an n-gon into n quads, each later level quadruples them, two triangles each.
  return cage.corners << (2 * (level - 1) + 1);
}

CageFaceCounts CountCageFaces(const PolyMesh& cage) {
  return {cage.face_count(), cage.face_vertices.size(), cage.all_triangles()};
}

std::uint64_t TessellatedTriangleCount(const CageFaceCounts& counts, int level) {
  return PredictTriangles(counts, counts.all_triangles, std::max(level, 0));
}

std::uint64_t TessellatedTriangleCount(const PolyMesh& cage, int level) {
  return TessellatedTriangleCount(CountCageFaces(cage), level);
}

TriangleMesh Tessellate(const PolyMesh& cage, const TessellateOptions& options,
                        TextureCache* textures, TessellateReport* report) {
  ValidateCage(cage);
  if (options.level < -1)
    throw InputError(cage.source + ": subdivision level " + std::to_string(options.level) +
                     " is invalid (-1 for automatic, or 0 and up)");
  if (options.max_level < 0 || options.max_level > 15)
    throw InputError(cage.source + ": maximum subdivision level " +
                     std::to_string(options.max_level) + " is outside 0 to 15 (OpenSubdiv's)");
  TessellateReport rep;
  int level = options.level;
  if (level < 0) {
    level = ChooseSubdivLevel(cage, options.target_edge_length, options.max_level);
  } else if (level > options.max_level) {
    AppendWarning(&rep.warning, "subdivision level " + std::to_string(level) + " capped at " +
                                    std::to_string(options.max_level));
    level = options.max_level;
  }
  auto finish = [&](TriangleMesh mesh) {
    mesh.materials = cage.materials;
    Displace(cage.source, mesh, textures, &rep.warning);
    DropUnusedVertices(mesh);
    rep.triangles = mesh.triangles.size();
    if (report) *report = rep;
    return mesh;
  };
  // Level 0 is the triangles as given, whether asked for or chosen: an automatic 0 means the
  // cage's edges are already shorter than the micro-edges the bake asks for (a dense scan, or a
  // coarse cage at a low vres), so its limit surface lies a fraction of an edge from it, below
  // what the voxels resolve; an explicit 0 means "my triangles". No refiner is built and the
  // normals are area-weighted: Far's limit normals of a dense scan cost several times the rest
  // of the bake, and non-manifold parts are harmless when nothing is subdivided.
  if (level == 0) {
    rep.scheme = "none";
    return finish(TriangulateCage(cage));
  }

  // OpenSubdiv's limit evaluation (Bfr) crashed on a face of 10,000 vertices and took minutes on
  // one of 3,000: a cage with a face beyond kMaxSubdivFaceSize is refused, naming the face.
  const auto largest = std::max_element(cage.face_sizes.begin(), cage.face_sizes.end());
  if (largest != cage.face_sizes.end() && *largest > kMaxSubdivFaceSize)
    throw InputError(cage.source + ": face " + std::to_string(largest - cage.face_sizes.begin()) +
                     " has " + std::to_string(*largest) + " vertices, more than the " +
                     std::to_string(kMaxSubdivFaceSize) +
                     " subdivision takes; triangulate it, or use subdivision level 0");

  Refiner r = BuildRefiner(cage);
  if (r.dropped_creases)
    AppendWarning(&rep.warning, std::to_string(r.dropped_creases) +
                                    " crease(s) ignored: their vertices share no edge");

  // OpenSubdiv subdivides non-manifold topology silently (shared/notes/dependencies.md); the
  // importers keep such faces as the file has them, so the count here sees them.
  const NonManifoldCount nm = CountNonManifold(r.refiner->GetLevel(0));
  const bool nonmanifold = nm.any();
  const std::string nm_text = std::to_string(nm.edges) + " non-manifold edge(s) and " +
                              std::to_string(nm.vertices) + " non-manifold vertex(es)";

  TriangleMesh mesh;
  if (nonmanifold) {
    if (!options.allow_nonmanifold)
      throw InputError(cage.source + ": cage has " + nm_text + " and needs subdivision level " +
                       std::to_string(level) +
                       "; fix the mesh or allow non-manifold input (svolod bake "
                       "--allow-nonmanifold) to bake it untessellated");
    AppendWarning(&rep.warning, "cage has " + nm_text + ": baked untessellated");
    mesh = TriangulateCage(cage);
    rep.level = 0;
    rep.untessellated = true;
    rep.scheme = "none";
  } else {
    const std::uint64_t predicted = PredictTriangles(CountCageFaces(cage), r.loop, level);
    if (predicted > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
      throw InputError(cage.source + ": subdivision level " + std::to_string(level) +
                       " would make " + std::to_string(predicted) + " triangles, too many");
    mesh = RefineToLimit(cage, r, level);
    rep.level = level;
    rep.scheme = r.loop ? "loop" : "catmull-clark";
  }
  return finish(std::move(mesh));
}

}  // namespace svolod::baker
