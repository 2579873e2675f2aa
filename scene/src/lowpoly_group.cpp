#include "svolod/scene/lowpoly_group.h"

#include <algorithm>
#include <cstring>
#include <fstream>

#include "svolod/baker/simplify.h"
#include "svolod/format/error.h"
#include "svolod/scene/bake_cache.h"
#include "svolod/scene/group_bake.h"
#include "svolod/scene/scene.h"

namespace svolod::scene {

namespace {

constexpr char kLowpolyMagic[8] = {'S', 'V', 'O', 'L', 'P', 'O', 'L', 'Y'};
constexpr std::uint32_t kHasNormals = 1, kHasUvs = 2;

struct LowpolyHeader {
  char magic[8];
  std::uint32_t version;
  std::uint32_t flags;
  std::uint64_t vertex_count;
  std::uint64_t triangle_count;
  std::uint32_t material_count;
  float error;
  char checksum[32];
};
static_assert(sizeof(LowpolyHeader) == 72);
static_assert(offsetof(LowpolyHeader, vertex_count) == 16);
static_assert(offsetof(LowpolyHeader, material_count) == 32);
static_assert(offsetof(LowpolyHeader, checksum) == 40);

// The largest fraction of its surface area a low-poly may lose. Flattening a curved surface within
// the error bound loses a few percent (chords of an arc); more means parts have vanished.
constexpr double kMaxAreaLoss = 0.1;

double SurfaceArea(const baker::TriangleMesh& mesh) {
  double area = 0;
  for (const auto& t : mesh.triangles) {
    const Vec3d a = Cast<double>(mesh.positions[t[0]]), b = Cast<double>(mesh.positions[t[1]]),
                c = Cast<double>(mesh.positions[t[2]]);
    area += 0.5 * Length(Cross(b - a, c - a));
  }
  return area;
}

std::string PayloadChecksum(std::span<const std::byte> payload) {
  ContentHasher h;
  h.Bytes(payload.data(), payload.size());
  return h.Hex();
}

// The payload's size for a header, or 0 when the counts cannot be a file's (overflow).
std::uint64_t PayloadBytes(const LowpolyHeader& h) {
  constexpr std::uint64_t kMaxCount = std::uint64_t{1} << 40;
  if (h.vertex_count > kMaxCount || h.triangle_count > kMaxCount) return 0;
  const std::uint64_t per_vertex = 12 + ((h.flags & kHasNormals) ? 12 : 0);
  const std::uint64_t per_triangle = 12 + 4 + ((h.flags & kHasUvs) ? 24 : 0);
  return per_vertex * h.vertex_count + per_triangle * h.triangle_count;
}

template <typename T>
void Append(std::vector<std::byte>& out, const std::vector<T>& v) {
  const std::size_t at = out.size(), bytes = v.size() * sizeof(T);
  out.resize(at + bytes);
  if (bytes > 0) std::memcpy(out.data() + at, v.data(), bytes);
}

template <typename T>
void Take(std::span<const std::byte>& in, std::vector<T>& v, std::size_t count) {
  v.resize(count);
  std::memcpy(v.data(), in.data(), count * sizeof(T));
  in = in.subspan(count * sizeof(T));
}

LowpolyHeader ReadHeader(std::span<const std::byte> bytes, const std::filesystem::path& path) {
  const auto fail = [&](const std::string& problem) {
    throw format::FormatError(path.string() + ": not a valid low-poly cache file: " + problem);
  };
  LowpolyHeader h;
  if (bytes.size() < sizeof h) fail("shorter than its header");
  std::memcpy(&h, bytes.data(), sizeof h);
  if (std::memcmp(h.magic, kLowpolyMagic, sizeof h.magic) != 0) fail("bad magic");
  if (h.version != kLowpolyFileVersion)
    fail("version " + std::to_string(h.version) + ", this build reads " +
         std::to_string(kLowpolyFileVersion));
  if (h.flags & ~(kHasNormals | kHasUvs)) fail("unknown flags");
  const std::uint64_t payload = PayloadBytes(h);
  if (payload == 0 && h.triangle_count + h.vertex_count > 0) fail("impossible counts");
  if (bytes.size() - sizeof h != payload)
    fail(std::to_string(bytes.size()) + " bytes where its counts need " +
         std::to_string(payload + sizeof h));
  return h;
}

}  // namespace

const char* GroupKindName(GroupKind kind) {
  switch (kind) {
    case GroupKind::kSvo:
      return "svo";
    case GroupKind::kLowpoly:
      return "lowpoly";
    case GroupKind::kTriangles:
      break;
  }
  return "triangles";
}

GroupKind ChooseGroupKind(const GroupCandidates& c) {
  if (c.forced && c.svo_bytes) return GroupKind::kSvo;
  const double limit = c.max_svo_fraction * static_cast<double>(c.triangle_bytes);
  const auto fits = [&](const std::optional<std::uint64_t>& bytes) {
    return bytes && static_cast<double>(*bytes) <= limit;
  };
  const bool svo = fits(c.svo_bytes), lowpoly = !c.forced && fits(c.lowpoly_bytes);
  if (svo && (!lowpoly || *c.svo_bytes <= *c.lowpoly_bytes)) return GroupKind::kSvo;
  return lowpoly ? GroupKind::kLowpoly : GroupKind::kTriangles;
}

double LowpolyTargetError(const GroupBake& group, double lowpoly_voxel_error) {
  return lowpoly_voxel_error * group.voxel_extent;
}

std::string LowpolyKey(const GroupBake& group, double target_error) {
  ContentHasher h;
  h.Text("svolod group lowpoly");
  h.Integer(kLowpolyFileVersion);
  h.Text(group.key);
  h.Integer(group.triangle_levels.size());
  for (const int level : group.triangle_levels) h.Integer(static_cast<std::uint64_t>(level));
  h.Number(target_error);
  return h.Hex();
}

baker::TriangleMesh SimplifyGroup(const baker::TriangleMesh& merged, double target_error,
                                  float* error) {
  baker::SimplifyOptions o;
  o.target_error = static_cast<float>(target_error);
  o.own_normals = true;  // as the baseline low-poly renders (svolod lowpoly, then render)
  baker::SimplifyReport report;
  baker::TriangleMesh low = baker::SimplifyMesh(merged, o, &report);
  *error = report.error;
  // meshoptimizer's error is the distance from what is kept to the original, so a part that
  // collapses away entirely (a leaf, a screw smaller than the bound) costs it nothing while the
  // image loses its pixels. Such a low-poly has no bounded error: there is none.
  if (SurfaceArea(low) < (1 - kMaxAreaLoss) * SurfaceArea(merged)) return {};
  return low;
}

std::vector<baker::Material> GroupMaterials(const Scene& scene,
                                            const std::vector<Instance>& instances,
                                            const GroupBake& group) {
  std::vector<baker::Material> materials;
  for (const int item : group.items) {
    const MeshAsset& asset =
        scene.meshes[static_cast<std::size_t>(instances[static_cast<std::size_t>(item)].mesh)];
    materials.insert(materials.end(), asset.materials.begin(), asset.materials.end());
  }
  return materials;
}

std::vector<std::byte> ReadLowpolyFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw format::IoError(path.string() + ": cannot open the low-poly cache file");
  const std::streamoff size = in.tellg();
  std::vector<std::byte> bytes(static_cast<std::size_t>(std::max<std::streamoff>(size, 0)));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!in) throw format::IoError(path.string() + ": cannot read the low-poly cache file");
  return bytes;
}

std::optional<LowpolyInfo> PeekLowpoly(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  LowpolyHeader h;
  if (!in.read(reinterpret_cast<char*>(&h), sizeof h)) return std::nullopt;
  if (std::memcmp(h.magic, kLowpolyMagic, sizeof h.magic) != 0 || h.version != kLowpolyFileVersion)
    return std::nullopt;
  return LowpolyInfo{h.vertex_count, h.triangle_count, h.material_count, h.error};
}

std::vector<std::byte> EncodeLowpoly(const baker::TriangleMesh& low, float error) {
  LowpolyHeader h{};
  std::memcpy(h.magic, kLowpolyMagic, sizeof h.magic);
  h.version = kLowpolyFileVersion;
  const bool normals = low.normals.size() == low.positions.size() && !low.normals.empty();
  const bool uvs = low.corner_uvs.size() == 3 * low.triangles.size() && !low.corner_uvs.empty();
  h.flags = (normals ? kHasNormals : 0) | (uvs ? kHasUvs : 0);
  h.vertex_count = low.positions.size();
  h.triangle_count = low.triangles.size();
  h.material_count = static_cast<std::uint32_t>(low.materials.size());
  h.error = error;
  std::vector<std::byte> out(sizeof h);  // the header goes in front once the checksum is known
  Append(out, low.positions);
  if (normals) Append(out, low.normals);
  Append(out, low.triangles);
  std::vector<std::uint32_t> materials = low.triangle_materials;
  materials.resize(low.triangles.size(), 0);
  Append(out, materials);
  if (uvs) Append(out, low.corner_uvs);
  const std::string checksum = PayloadChecksum(std::span(out).subspan(sizeof h));
  std::memcpy(h.checksum, checksum.data(), sizeof h.checksum);
  std::memcpy(out.data(), &h, sizeof h);
  return out;
}

LowpolyInfo CheckLowpoly(std::span<const std::byte> bytes, const std::filesystem::path& path) {
  const LowpolyHeader h = ReadHeader(bytes, path);
  const std::span<const std::byte> payload = bytes.subspan(sizeof h);
  if (PayloadChecksum(payload) != std::string(h.checksum, sizeof h.checksum))
    throw format::FormatError(path.string() +
                              ": not a valid low-poly cache file: checksum mismatch");
  const std::size_t vertex_bytes = ((h.flags & kHasNormals) ? 24 : 12) * h.vertex_count;
  const auto* indices = payload.data() + vertex_bytes;
  for (std::uint64_t i = 0; i < 3 * h.triangle_count; ++i) {
    std::uint32_t v;
    std::memcpy(&v, indices + 4 * i, 4);
    if (v >= h.vertex_count)
      throw format::FormatError(path.string() + ": not a valid low-poly cache file: triangle " +
                                std::to_string(i / 3) + " names vertex " + std::to_string(v) +
                                " of " + std::to_string(h.vertex_count));
  }
  const auto* materials = indices + 12 * h.triangle_count;
  for (std::uint64_t t = 0; t < h.triangle_count; ++t) {
    std::uint32_t m;
    std::memcpy(&m, materials + 4 * t, 4);
    if (m >= std::max<std::uint32_t>(h.material_count, 1))
      throw format::FormatError(path.string() + ": not a valid low-poly cache file: triangle " +
                                std::to_string(t) + " names material " + std::to_string(m) +
                                " of " + std::to_string(h.material_count));
  }
  return {h.vertex_count, h.triangle_count, h.material_count, h.error};
}

baker::TriangleMesh DecodeLowpoly(std::span<const std::byte> bytes,
                                  std::vector<baker::Material> materials,
                                  const std::filesystem::path& path) {
  const LowpolyInfo info = CheckLowpoly(bytes, path);
  if (info.materials != materials.size())
    throw format::FormatError(
        path.string() + ": not a valid low-poly cache file: " + std::to_string(info.materials) +
        " materials where its group has " + std::to_string(materials.size()));
  LowpolyHeader h;
  std::memcpy(&h, bytes.data(), sizeof h);
  std::span<const std::byte> in = bytes.subspan(sizeof h);
  baker::TriangleMesh mesh;
  Take(in, mesh.positions, info.vertices);
  if (h.flags & kHasNormals) Take(in, mesh.normals, info.vertices);
  Take(in, mesh.triangles, info.triangles);
  Take(in, mesh.triangle_materials, info.triangles);
  if (h.flags & kHasUvs) Take(in, mesh.corner_uvs, 3 * info.triangles);
  mesh.materials = std::move(materials);
  return mesh;
}

}  // namespace svolod::scene
