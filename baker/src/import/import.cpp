// ImportMesh: picks the reader by extension and checks what every reader must hand on, so that
// tessellation can index without checking (OpenSubdiv's behaviour on a bad index is undefined).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <system_error>

#include "import_internal.h"
#include "svolod/baker/import.h"
#include "svolod/format/error.h"
#include "svolod/format/limits.h"

namespace svolod::baker {
namespace import {

void Fail(const std::filesystem::path& path, const std::string& problem) {
  throw InputError(path.string() + ": " + format::OneLine(problem));
}

// glTF URIs are percent-encoded (RFC 3986); MTL and JSON references are plain paths, for which
// decoding is harmless unless a file name really contains "%xx".
static std::string PercentDecode(const std::string& uri) {
  std::string out;
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() &&
        std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
      out += static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

std::string ResolveTexturePath(const std::filesystem::path& asset_dir,
                               const std::string& reference) {
  if (reference.empty()) return {};
  std::string decoded =
      reference.find('%') != std::string::npos ? PercentDecode(reference) : reference;
  // MTL files written on Windows use backslashes.
  std::replace(decoded.begin(), decoded.end(), '\\', '/');
  const std::filesystem::path texture(decoded);
  if (texture.is_absolute()) return texture.lexically_normal().string();
  return (asset_dir / texture).lexically_normal().string();
}

void ForEachStatement(
    const std::filesystem::path& path,
    const std::function<void(std::size_t, std::string_view, std::string_view)>& visit) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open");
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::string_view rest = Trim(line);
    if (rest.empty() || rest.front() == '#') continue;
    const std::string_view keyword = NextToken(rest);
    visit(number, keyword, rest);
  }
  if (in.bad()) Fail(path, "read error");
}

namespace {
// The notes of the ImportMesh call running on this thread (a library does not write to stderr;
// the caller decides where warnings go).
thread_local std::vector<std::string>* notes = nullptr;
}  // namespace

void Note(const std::filesystem::path& path, const std::string& message) {
  if (notes) notes->push_back(path.string() + ": " + format::OneLine(message));
}

static std::string LowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// The PolyMesh invariants of mesh.h, checked once for every reader.
static void CheckMesh(const std::filesystem::path& path, PolyMesh& mesh) {
  if (mesh.face_sizes.empty()) Fail(path, "no faces (svolod bakes surfaces)");
  for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    for (int a = 0; a < 3; ++a) {
      const float c = mesh.positions[v][a];
      if (!std::isfinite(c)) Fail(path, "vertex " + std::to_string(v) + " is not finite");
      if (std::abs(c) > format::kMaxCoordinate)
        Fail(path, "vertex " + std::to_string(v) + " has the coordinate " + std::to_string(c) +
                       ", beyond the 1e15 that float rays resolve");
    }
  std::size_t corners = 0;
  for (std::uint32_t n : mesh.face_sizes) {
    if (n < 3) Fail(path, "a face has fewer than 3 vertices");
    corners += n;
  }
  if (corners != mesh.face_vertices.size()) Fail(path, "face index count mismatch (reader bug)");
  for (std::uint32_t v : mesh.face_vertices)
    if (v >= mesh.positions.size()) Fail(path, "face vertex index out of range");
  if (!mesh.face_uvs.empty()) {
    if (mesh.face_uvs.size() != corners) Fail(path, "face UV count mismatch (reader bug)");
    for (std::uint32_t t : mesh.face_uvs)
      if (t >= mesh.uvs.size()) Fail(path, "face UV index out of range");
  }
  if (mesh.materials.empty()) mesh.materials.emplace_back();
  if (!mesh.face_materials.empty()) {
    if (mesh.face_materials.size() != mesh.face_sizes.size())
      Fail(path, "face material count mismatch (reader bug)");
    for (std::uint32_t m : mesh.face_materials)
      if (m >= mesh.materials.size()) Fail(path, "face material index out of range");
  }
  for (const Crease& c : mesh.creases)
    if (c.v0 >= mesh.positions.size() || c.v1 >= mesh.positions.size())
      Fail(path, "crease vertex index out of range");
  for (const Corner& c : mesh.corners)
    if (c.v >= mesh.positions.size()) Fail(path, "corner vertex index out of range");
}

}  // namespace import

namespace {

void RequireRegularFile(const std::filesystem::path& path) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status)) import::Fail(path, "no such file");
  if (!std::filesystem::is_regular_file(status)) import::Fail(path, "not a regular file");
}

// Collects the import's notes (import::Note) for the duration of one call.
struct NoteScope {
  explicit NoteScope(std::vector<std::string>* sink) { import::notes = sink; }
  ~NoteScope() { import::notes = nullptr; }
};

}  // namespace

GltfScene ImportGltfScene(const std::filesystem::path& path) {
  RequireRegularFile(path);
  const std::string ext = import::LowerExtension(path);
  if (ext != ".gltf" && ext != ".glb") import::Fail(path, "not a glTF file (.gltf or .glb)");
  std::vector<std::string> notes;
  GltfScene scene;
  {
    NoteScope scope(&notes);
    scene = import::ImportGltfSceneFile(path);
  }
  for (PolyMesh& mesh : scene.meshes)
    if (!mesh.face_sizes.empty()) import::CheckMesh(path, mesh);
  scene.warnings = std::move(notes);
  return scene;
}

PolyMesh ImportMesh(const std::filesystem::path& path) {
  RequireRegularFile(path);
  const std::string ext = import::LowerExtension(path);
  std::vector<std::string> notes;
  NoteScope scope(&notes);
  PolyMesh mesh;
  if (ext == ".obj" || ext == ".ply" || ext == ".off" || ext == ".stl")
    mesh = import::ImportWithOpenMesh(path);
  else if (ext == ".drc")
    mesh = import::ImportDraco(path);
  else if (ext == ".gltf" || ext == ".glb")
    mesh = import::ImportGltf(path);
  else
    import::Fail(path, "unknown mesh format '" + ext +
                           "' (expected .obj, .ply, .off, .stl, .drc, .gltf or .glb)");
  mesh.source = path.string();
  import::CheckMesh(path, mesh);
  mesh.warnings.insert(mesh.warnings.end(), notes.begin(), notes.end());
  return mesh;
}

}  // namespace svolod::baker
