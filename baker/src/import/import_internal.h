// Shared pieces of the importers (baker/src/import/): one reader per file, dispatched by
// import.cpp.
#pragma once

#include <array>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "svolod/baker/error.h"
#include "svolod/baker/import.h"
#include "svolod/baker/material.h"
#include "svolod/baker/mesh.h"

namespace draco {
class Mesh;
}

namespace svolod::baker::import {

// Line-based text formats (OBJ, MTL): blanks around and between tokens.
inline std::string_view Trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

// Splits off the next blank-separated token of `rest` (empty at the end of the line).
inline std::string_view NextToken(std::string_view& rest) {
  rest = Trim(rest);
  const auto end = rest.find_first_of(" \t");
  const std::string_view token = rest.substr(0, end);
  rest = end == std::string_view::npos ? std::string_view{} : rest.substr(end);
  return token;
}

// The line-oriented text formats (OBJ, MTL): calls visit(line_number, keyword, rest) for every
// line that is neither blank nor a comment; rest is the line after the keyword. Throws
// InputError naming the path when it cannot be read.
void ForEachStatement(
    const std::filesystem::path& path,
    const std::function<void(std::size_t, std::string_view, std::string_view)>& visit);

// The whole token as a number, locale-independent (std::from_chars); a leading '+' is allowed.
template <typename T>
bool ParseNumber(std::string_view token, T& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  return error == std::errc() && end == token.data() + token.size();
}

// Throws InputError("<path>: <problem>"), the problem folded onto one line.
[[noreturn]] void Fail(const std::filesystem::path& path, const std::string& problem);

// A texture reference in an asset, made usable from the working directory.
std::string ResolveTexturePath(const std::filesystem::path& asset_dir,
                               const std::string& reference);

// A one-line note on stderr for input that is skipped rather than refused.
void Note(const std::filesystem::path& path, const std::string& message);

PolyMesh ImportWithOpenMesh(const std::filesystem::path& path);    // .obj .ply .off .stl
PolyMesh ImportDraco(const std::filesystem::path& path);           // .drc
PolyMesh ImportGltf(const std::filesystem::path& path);            // .gltf .glb
GltfScene ImportGltfSceneFile(const std::filesystem::path& path);  // .gltf .glb, per mesh

// Decodes a Draco bitstream that must hold a triangle mesh with faces (a point cloud is refused).
std::unique_ptr<draco::Mesh> DecodeDracoMesh(const std::filesystem::path& path, const char* data,
                                             std::size_t size);

// What svolod needs from an OBJ file beyond OpenMesh's reading of it.
struct ObjExtras {
  std::size_t vertex_count = 0;  // "v" lines
  // Per face OpenMesh keeps (3 or more distinct vertices), in file order: index into
  // material_names of the face's `usemtl`, or kNoMaterial before the first one.
  static constexpr std::uint32_t kNoMaterial = 0xffffffffu;
  std::vector<std::uint32_t> face_material;
  std::vector<std::string> material_names;                // in order of first use
  std::vector<std::filesystem::path> material_libraries;  // mtllib, resolved
  std::vector<Crease> creases;
  std::vector<Corner> corners;
};
// Scans an OBJ file; an out-of-range face or tag index is an InputError naming the line.
ObjExtras ScanObjExtras(const std::filesystem::path& path);

// What a header declares, for checking what a reader returns against it.
struct DeclaredCounts {
  std::uint64_t vertices = 0, faces = 0;
  bool vertices_known = true;  // STL declares facets only (readers merge their corners)
};

// Validates a PLY header before OpenMesh reads the file (ply.cpp): a format, at least
// one element, known property types, end_header, and element counts the file's size can hold
// (OpenMesh reserves what the header says). Throws InputError naming the problem.
DeclaredCounts CheckPlyHeader(const std::filesystem::path& path);
// The same for OFF's "nv nf ne" line (the count line after the OFF keyword), and an ASCII body
// that holds as many records as it declares; nullopt for binary OFF, whose counts are binary.
std::optional<DeclaredCounts> CheckOffHeader(const std::filesystem::path& path);
// An STL's facets, binary (its count, which must match the file's size) or ASCII (its facet
// lines); every vertex value must be a finite number (OpenMesh drops a facet with a NaN).
DeclaredCounts CheckStl(const std::filesystem::path& path);

// Receives the records of a binary PLY as ReadBinaryPly reads them, in file order.
struct PlyRecords {
  std::function<void(std::uint64_t vertices, std::uint64_t faces)> reserve;
  std::function<void(const float position[3])> vertex;
  std::function<void(std::span<const std::int64_t> corners)> face;
};
// Reads the body of a binary PLY (either byte order) laid out as scans and exporters write it:
// the elements `vertex` (scalar properties only, x, y and z float or double among them, no
// texture coordinates) and `face` (one list, vertex_indices or vertex_index, of integers), in
// that order. Streamed in chunks, without OpenMesh's istream reads of one value at a time.
// Returns false, having read nothing, for any other layout (OpenMesh's reader takes it); a body
// cut short ends the records early (the caller compares them with the header). The header must
// have passed CheckPlyHeader.
bool ReadBinaryPly(const std::filesystem::path& path, const PlyRecords& records);

// The triangles of a PLY file's `tristrips` element (none without one): each `vertex_indices`
// list is a strip, -1 restarts it, winding alternates, triangles with a repeated vertex are
// skipped. An index outside [0, vertex_count) is an InputError.
std::vector<std::array<std::uint32_t, 3>> ReadPlyTristrips(const std::filesystem::path& path,
                                                           std::size_t vertex_count);

// Reads the materials of a Wavefront MTL file (the mapping is documented in import.h).
std::vector<Material> ReadMtlFile(const std::filesystem::path& path);

}  // namespace svolod::baker::import
