// Draco bitstreams (.drc) through draco::Decoder, which reads every released bitstream version
// (legacy 0.9/1.x streams included). Draco meshes are triangles; each attribute has its own value
// table indexed through points, which maps directly onto PolyMesh's positions and face-varying
// UV tables.
#include <draco/compression/config/compression_shared.h>
#include <draco/compression/decode.h>
#include <draco/compression/point_cloud/point_cloud_decoder.h>
#include <draco/core/varint_decoding.h>
#include <draco/mesh/mesh.h>
#include <draco/metadata/metadata_decoder.h>

#include <fstream>
#include <iterator>

#include "import_internal.h"
#include "svolod/baker/memory_budget.h"

namespace svolod::baker::import {
namespace {

// The face and point counts a mesh bitstream declares, read the way the decoder reads them
// (header, metadata, then the connectivity's leading counts) before any of it is decoded.
struct DracoDeclaredCounts {
  std::uint64_t faces = 0;
  std::uint64_t points = 0;
};

bool DecodeCount(draco::DecoderBuffer& buffer, bool fixed_width, std::uint32_t& value) {
  return fixed_width ? buffer.Decode(&value) : draco::DecodeVarint(&value, &buffer);
}

std::optional<DracoDeclaredCounts> ReadDeclaredCounts(const char* data, std::size_t size) {
  draco::DecoderBuffer buffer;
  buffer.Init(data, size);
  draco::DracoHeader header;
  if (!draco::PointCloudDecoder::DecodeHeader(&buffer, &header).ok() ||
      header.encoder_type != draco::TRIANGULAR_MESH)
    return std::nullopt;  // the decoder names what is wrong with the header, or the point cloud
  const auto version = static_cast<std::uint16_t>(
      DRACO_BITSTREAM_VERSION(header.version_major, header.version_minor));
  buffer.set_bitstream_version(version);
  if (version >= DRACO_BITSTREAM_VERSION(1, 3) && (header.flags & METADATA_FLAG_MASK)) {
    draco::GeometryMetadata metadata;
    if (!draco::MetadataDecoder().DecodeGeometryMetadata(&buffer, &metadata)) return std::nullopt;
  }
  DracoDeclaredCounts counts;
  std::uint32_t faces = 0, points = 0;
  if (header.encoder_method == draco::MESH_SEQUENTIAL_ENCODING) {
    const bool fixed = version < DRACO_BITSTREAM_VERSION(2, 2);
    if (!DecodeCount(buffer, fixed, faces) || !DecodeCount(buffer, fixed, points))
      return std::nullopt;
  } else if (header.encoder_method == draco::MESH_EDGEBREAKER_ENCODING) {
    std::uint8_t traversal_type = 0;
    if (!buffer.Decode(&traversal_type)) return std::nullopt;
    const bool fixed = version < DRACO_BITSTREAM_VERSION(2, 0);
    std::uint32_t new_vertices = 0;
    if (version < DRACO_BITSTREAM_VERSION(2, 2) && !DecodeCount(buffer, fixed, new_vertices))
      return std::nullopt;
    if (!DecodeCount(buffer, fixed, points) || !DecodeCount(buffer, fixed, faces))
      return std::nullopt;
  } else {
    return std::nullopt;
  }
  counts.faces = faces;
  counts.points = points;
  return counts;
}

// Draco's decoder sizes its tables from the counts in the stream before it reads the data they
// count, so a few hundred bytes can ask for gigabytes. The most compressible mesh there is, a
// flat regular grid at 8-bit quantization and the densest settings, holds about 10 faces per
// byte; 256 per byte leaves room for anything real and bounds the decoder's tables by the file.
constexpr std::uint64_t kMaxDracoElementsPerByte = 256;
// The decoder's corner table, face list, attribute maps and values, and this importer's copy.
constexpr std::uint64_t kDracoBytesPerFace = 96;
constexpr std::uint64_t kDracoBytesPerPoint = 64;

void CheckDeclaredCounts(const std::filesystem::path& path, const char* data, std::size_t size) {
  const std::optional<DracoDeclaredCounts> counts = ReadDeclaredCounts(data, size);
  if (!counts) return;  // the decoder names what is wrong with the header
  const std::uint64_t most = kMaxDracoElementsPerByte * size;
  if (counts->faces > most || counts->points > most)
    Fail(path, "declares " + std::to_string(counts->faces) + " faces and " +
                   std::to_string(counts->points) + " points, more than " + std::to_string(size) +
                   " bytes can hold");
  const std::uint64_t needed =
      counts->faces * kDracoBytesPerFace + counts->points * kDracoBytesPerPoint;
  const std::uint64_t available = AvailableMemoryBytes();
  if (needed > available)
    Fail(path, "decoding its " + std::to_string(counts->faces) + " faces needs about " +
                   FormatBytes(needed) + "; this process may use " + FormatBytes(available));
}

}  // namespace

std::unique_ptr<draco::Mesh> DecodeDracoMesh(const std::filesystem::path& path, const char* data,
                                             std::size_t size) {
  CheckDeclaredCounts(path, data, size);
  draco::DecoderBuffer buffer;
  buffer.Init(data, size);
  auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
  if (!type.ok()) Fail(path, "not a Draco bitstream (" + type.status().error_msg_string() + ")");
  if (type.value() == draco::POINT_CLOUD)
    Fail(path, "is a point cloud (no faces); svolod bakes surfaces");
  if (type.value() != draco::TRIANGULAR_MESH) Fail(path, "not a Draco mesh");
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok())
    Fail(path, "Draco cannot decode it (" + decoded.status().error_msg_string() + ")");
  std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  if (!mesh || mesh->num_faces() == 0)
    Fail(path, "is a point cloud (no faces); svolod bakes surfaces");
  return mesh;
}

PolyMesh ImportDraco(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open");
  const std::vector<char> bytes{std::istreambuf_iterator<char>(in), {}};
  if (bytes.empty()) Fail(path, "empty file");
  const std::unique_ptr<draco::Mesh> dmesh = DecodeDracoMesh(path, bytes.data(), bytes.size());

  const draco::PointAttribute* position =
      dmesh->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (!position || position->num_components() < 3) Fail(path, "no 3D POSITION attribute");
  const draco::PointAttribute* texcoord =
      dmesh->GetNamedAttribute(draco::GeometryAttribute::TEX_COORD);
  if (texcoord && texcoord->num_components() < 2) texcoord = nullptr;

  PolyMesh mesh;
  mesh.positions.resize(position->size());
  for (draco::AttributeValueIndex i(0); i < static_cast<std::uint32_t>(position->size()); ++i)
    if (!position->ConvertValue<float>(i, 3, &mesh.positions[i.value()].x))
      Fail(path, "POSITION values cannot be read as floats");
  if (texcoord) {
    mesh.uvs.resize(texcoord->size());
    for (draco::AttributeValueIndex i(0); i < static_cast<std::uint32_t>(texcoord->size()); ++i)
      if (!texcoord->ConvertValue<float>(i, 2, &mesh.uvs[i.value()].x))
        Fail(path, "TEX_COORD values cannot be read as floats");
  }

  // A face whose corners share a position is a zero-area sliver that subdivision cannot take.
  std::size_t degenerate = 0;
  mesh.face_sizes.reserve(dmesh->num_faces());
  mesh.face_vertices.reserve(3 * std::size_t{dmesh->num_faces()});
  for (draco::FaceIndex f(0); f < dmesh->num_faces(); ++f) {
    const draco::Mesh::Face& face = dmesh->face(f);
    std::uint32_t v[3];
    for (int c = 0; c < 3; ++c) {
      if (face[c].value() >= dmesh->num_points()) Fail(path, "face point index out of range");
      v[c] = position->mapped_index(face[c]).value();
    }
    if (v[0] == v[1] || v[1] == v[2] || v[2] == v[0]) {
      ++degenerate;
      continue;
    }
    mesh.face_sizes.push_back(3);
    mesh.face_vertices.insert(mesh.face_vertices.end(), v, v + 3);
    if (texcoord)
      for (int c = 0; c < 3; ++c) mesh.face_uvs.push_back(texcoord->mapped_index(face[c]).value());
  }
  if (degenerate > 0) Note(path, std::to_string(degenerate) + " degenerate triangle(s) dropped");
  return mesh;
}

}  // namespace svolod::baker::import
