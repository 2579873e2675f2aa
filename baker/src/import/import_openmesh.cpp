// OBJ, PLY, OFF and STL through OpenMesh's readers (binary PLY of the common layout through
// ply.cpp's ReadBinaryPly), into a polygon mesh kept as it is (the subdivision cage), plus the
// OBJ extras of obj_extras.cpp and the MTL materials of mtl.cpp.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <unordered_map>

#include "import_internal.h"

namespace svolod::baker::import {
namespace {

// UV values shared by corners must keep one index: OpenSubdiv derives face-varying seams from
// index sharing. OpenMesh's readers hand one value per corner, so equal values are merged again.
class UvTable {
 public:
  std::uint32_t Index(const OpenMesh::Vec2f& uv) {
    std::uint64_t key = 0;
    std::memcpy(&key, uv.data(), sizeof(key));
    const auto [it, inserted] = index_.try_emplace(key, static_cast<std::uint32_t>(uvs_.size()));
    if (inserted) uvs_.push_back({uv[0], uv[1]});
    return it->second;
  }
  std::vector<Vec2f>& uvs() { return uvs_; }

 private:
  std::unordered_map<std::uint64_t, std::uint32_t> index_;
  std::vector<Vec2f> uvs_;
};

// What OpenMesh's readers parse, received straight into face-vertex arrays: no halfedge
// connectivity is built (for a 1.1M-triangle PLY that was most of the load time), and faces stay
// as the file has them, non-manifold ones included, for Tessellate's non-manifold policy to
// judge (OpenMesh's own importer detached them silently by duplicating their vertices). It keeps
// no face with an index out of range (counted: the import then fails) or with fewer than three
// distinct vertices (counted: dropped with a note). Everything the readers offer beyond
// positions, faces and UVs is ignored.
class PlainImporter final : public OpenMesh::IO::BaseImporter {
 public:
  using Vec2f = OpenMesh::Vec2f;
  using Vec3f = OpenMesh::Vec3f;
  using VertexHandle = OpenMesh::VertexHandle;
  using FaceHandle = OpenMesh::FaceHandle;
  using HalfedgeHandle = OpenMesh::HalfedgeHandle;

  std::vector<svolod::Vec3f> positions;
  std::vector<std::uint32_t> face_sizes, face_starts, face_vertices;
  std::vector<Vec2f> corner_uvs;  // parallel to face_vertices once any face has texcoords
  std::vector<Vec2f> vertex_uvs;  // parallel to positions once any vertex has one
  bool has_corner_uvs = false, has_vertex_uvs = false;
  // Where each face starts, for texcoords given per face; false where none can come (a fifth of
  // a large binary PLY's arrays).
  bool keep_face_starts = true;
  // Faces offered by the reader and not kept: with an index out of range (the first one kept
  // for the message), and degenerate ones (fewer than three distinct vertices).
  std::size_t faces_offered = 0, out_of_range_faces = 0, degenerate_faces = 0;
  std::size_t first_bad_face = 0;
  int first_bad_index = 0;

  VertexHandle add_vertex(const Vec3f& p) override {
    positions.push_back({p[0], p[1], p[2]});
    if (has_vertex_uvs) vertex_uvs.emplace_back(0, 0);
    return VertexHandle(static_cast<int>(positions.size() - 1));
  }
  VertexHandle add_vertex() override { return add_vertex(Vec3f(0, 0, 0)); }
  void set_point(VertexHandle vh, const Vec3f& p) override {
    if (Valid(vh)) positions[static_cast<std::size_t>(vh.idx())] = {p[0], p[1], p[2]};
  }
  FaceHandle add_face(const VHandles& corners) override {
    const std::size_t face = faces_offered++;
    for (const VertexHandle vh : corners)
      if (!Valid(vh)) {
        if (out_of_range_faces++ == 0) first_bad_face = face, first_bad_index = vh.idx();
        return FaceHandle();
      }
    bool degenerate = corners.size() < 3;
    if (corners.size() <= 16) {
      for (std::size_t i = 0; i < corners.size() && !degenerate; ++i)
        for (std::size_t j = 0; j < i; ++j) degenerate = degenerate || corners[j] == corners[i];
    } else {  // a face of a million corners took minutes pair by pair
      sorted_.assign(corners.begin(), corners.end());
      std::sort(sorted_.begin(), sorted_.end());
      degenerate = std::adjacent_find(sorted_.begin(), sorted_.end()) != sorted_.end();
    }
    if (degenerate) {
      ++degenerate_faces;
      return FaceHandle();
    }
    if (keep_face_starts) face_starts.push_back(static_cast<std::uint32_t>(face_vertices.size()));
    face_sizes.push_back(static_cast<std::uint32_t>(corners.size()));
    for (const VertexHandle vh : corners)
      face_vertices.push_back(static_cast<std::uint32_t>(vh.idx()));
    if (has_corner_uvs) corner_uvs.resize(face_vertices.size(), Vec2f(0, 0));
    return FaceHandle(static_cast<int>(face_sizes.size() - 1));
  }
  // Texcoords of a face's corners from corner `first` on, as OpenMesh's importer assigns them.
  void add_face_texcoords(FaceHandle fh, VertexHandle first,
                          const std::vector<Vec2f>& uvs) override {
    if (!keep_face_starts || !fh.is_valid() ||
        static_cast<std::size_t>(fh.idx()) >= face_sizes.size())
      return;
    if (!has_corner_uvs) corner_uvs.resize(face_vertices.size(), Vec2f(0, 0));
    has_corner_uvs = true;
    const std::uint32_t start = face_starts[static_cast<std::size_t>(fh.idx())];
    const std::uint32_t n = face_sizes[static_cast<std::size_t>(fh.idx())];
    std::uint32_t k = 0;
    while (k < n && face_vertices[start + k] != static_cast<std::uint32_t>(first.idx())) ++k;
    if (k == n) k = 0;
    for (std::size_t i = 0; i < uvs.size() && i < n; ++i) corner_uvs[start + (k + i) % n] = uvs[i];
  }
  void add_face_texcoords(FaceHandle fh, VertexHandle first,
                          const std::vector<Vec3f>& uvs) override {
    std::vector<Vec2f> uv2;
    for (const Vec3f& t : uvs) uv2.emplace_back(t[0], t[1]);
    add_face_texcoords(fh, first, uv2);
  }
  void set_texcoord(VertexHandle vh, const Vec2f& t) override {
    if (!Valid(vh)) return;
    if (!has_vertex_uvs) vertex_uvs.resize(positions.size(), Vec2f(0, 0));
    has_vertex_uvs = true;
    vertex_uvs[static_cast<std::size_t>(vh.idx())] = t;
  }
  void set_texcoord(VertexHandle vh, const Vec3f& t) override {
    set_texcoord(vh, Vec2f(t[0], t[1]));
  }
  void reserve(unsigned int vertices, unsigned int, unsigned int faces) override {
    positions.reserve(vertices);
    face_sizes.reserve(faces);
    if (keep_face_starts) face_starts.reserve(faces);
    face_vertices.reserve(3 * std::size_t{faces});
  }
  std::size_t n_vertices() const override { return positions.size(); }
  std::size_t n_faces() const override { return face_sizes.size(); }
  std::size_t n_edges() const override { return 0; }

  // Ignored: connectivity the readers of these formats do not send, and attributes the bake
  // does not use (normals come from the limit surface, colours and status not at all).
  HalfedgeHandle add_edge(VertexHandle, VertexHandle) override { return HalfedgeHandle(); }
  FaceHandle add_face(HalfedgeHandle) override { return FaceHandle(); }
  void set_face_texindex(FaceHandle, int) override {}
  void set_halfedge(VertexHandle, HalfedgeHandle) override {}
  void set_normal(VertexHandle, const Vec3f&) override {}
  void set_normal(VertexHandle, const OpenMesh::Vec3d&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(VertexHandle, const Vec3f&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec4f&) override {}
  void set_status(VertexHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_next(HalfedgeHandle, HalfedgeHandle) override {}
  void set_face(HalfedgeHandle, FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(HalfedgeHandle, const Vec2f&) override {}
  void set_texcoord(HalfedgeHandle, const Vec3f&) override {}
  void set_status(HalfedgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const Vec3f&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4f&) override {}
  void set_status(OpenMesh::EdgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_normal(FaceHandle, const Vec3f&) override {}
  void set_normal(FaceHandle, const OpenMesh::Vec3d&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(FaceHandle, const Vec3f&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec4f&) override {}
  void set_status(FaceHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

 private:
  VHandles sorted_;  // a large face's corners, sorted to find a repeated one
  bool Valid(VertexHandle vh) const {
    return vh.idx() >= 0 && static_cast<std::size_t>(vh.idx()) < positions.size();
  }
};

void AssignObjMaterials(const std::filesystem::path& path, const ObjExtras& extras,
                        PolyMesh& mesh) {
  if (extras.material_names.empty()) return;  // one default material
  std::map<std::string, Material> library;
  for (const std::filesystem::path& mtl : extras.material_libraries) {
    if (!std::filesystem::is_regular_file(mtl)) {
      Note(path, "material library " + mtl.string() + " not found; its materials get defaults");
      continue;
    }
    for (Material& m : ReadMtlFile(mtl)) library.try_emplace(m.name, std::move(m));
  }
  for (const std::string& name : extras.material_names) {
    const auto found = library.find(name);
    Material m = found != library.end() ? found->second : Material{};
    m.name = name;
    mesh.materials.push_back(std::move(m));
  }
  // Faces before the first usemtl take "default" (a slot of its own unless usemtl named it).
  std::uint32_t unnamed = ObjExtras::kNoMaterial;
  mesh.face_materials.reserve(extras.face_material.size());
  for (std::uint32_t m : extras.face_material) {
    if (m == ObjExtras::kNoMaterial) {
      if (unnamed == ObjExtras::kNoMaterial) {
        const auto it = std::find_if(mesh.materials.begin(), mesh.materials.end(),
                                     [](const Material& x) { return x.name == "default"; });
        unnamed = static_cast<std::uint32_t>(it - mesh.materials.begin());
        if (it == mesh.materials.end()) mesh.materials.emplace_back();
      }
      m = unnamed;
    }
    mesh.face_materials.push_back(m);
  }
}

// OpenMesh reports on omerr (stderr) what this importer either refuses with a line number or
// notes itself ("complex edge", "Material not defined"); silenced while reading.
class QuietOpenMesh {
 public:
  QuietOpenMesh() : was_enabled_(omerr().is_enabled()) { omerr().disable(); }
  ~QuietOpenMesh() {
    if (was_enabled_) omerr().enable();
  }
  QuietOpenMesh(const QuietOpenMesh&) = delete;
  QuietOpenMesh& operator=(const QuietOpenMesh&) = delete;

 private:
  bool was_enabled_;
};

}  // namespace

PolyMesh ImportWithOpenMesh(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const bool is_obj = ext == ".obj";
  // Scanned first: it refuses bad indices with a line number, where OpenMesh would only print a
  // warning and drop the face.
  ObjExtras extras;
  if (is_obj) extras = ScanObjExtras(path);
  std::optional<DeclaredCounts> declared;
  if (ext == ".ply") declared = CheckPlyHeader(path);
  if (ext == ".off") declared = CheckOffHeader(path);
  if (ext == ".stl") declared = CheckStl(path);

  PlainImporter importer;
  // A binary PLY of positions and faces, the common case of large scans, is read directly into
  // the importer, without texcoords; anything else goes to OpenMesh.
  OpenMesh::IO::BaseImporter::VHandles handles;
  bool read =
      ext == ".ply" &&
      ReadBinaryPly(
          path, {[&](std::uint64_t v, std::uint64_t f) {
                   importer.keep_face_starts = false;
                   importer.reserve(static_cast<unsigned>(v), 0, static_cast<unsigned>(f));
                 },
                 [&](const float p[3]) { importer.add_vertex(OpenMesh::Vec3f(p[0], p[1], p[2])); },
                 [&](std::span<const std::int64_t> corners) {
                   handles.clear();
                   for (const std::int64_t c : corners) handles.emplace_back(static_cast<int>(c));
                   importer.add_face(handles);
                 }});
  if (!read) {
    OpenMesh::IO::Options options =
        OpenMesh::IO::Options::VertexTexCoord | OpenMesh::IO::Options::FaceTexCoord;
    // OpenMesh picks its reader by extension, case-sensitively; ours is lower-cased. Its readers
    // are process-wide singletons that keep the file being read in members (the OBJ reader its
    // path and materials), and omerr is global: one read at a time, as a scene's cages imported
    // on demand (CageHandle) are imported from the render's threads.
    static std::mutex openmesh_mutex;
    const std::lock_guard<std::mutex> lock(openmesh_mutex);
    const QuietOpenMesh quiet;
    read = OpenMesh::IO::IOManager().read(path.string(), importer, options);
  }
  if (!read)
    Fail(path, "OpenMesh cannot read it as " + ext.substr(1) + " (missing, damaged or empty)");
  // What the reader dropped or missed is an error, not a smaller mesh: an index out of range, a
  // file cut short of what its header declares. Degenerate faces are dropped with a note.
  if (importer.out_of_range_faces > 0)
    Fail(path, "face " + std::to_string(importer.first_bad_face) + " refers to vertex " +
                   std::to_string(importer.first_bad_index) + ", but the file has " +
                   std::to_string(importer.positions.size()) + " vertices (" +
                   std::to_string(importer.out_of_range_faces) + " such faces)");
  if (declared && ((declared->vertices_known && importer.positions.size() != declared->vertices) ||
                   importer.faces_offered != declared->faces))
    Fail(path, "the header declares " + std::to_string(declared->vertices) + " vertices and " +
                   std::to_string(declared->faces) + " faces; the reader found " +
                   std::to_string(importer.positions.size()) + " and " +
                   std::to_string(importer.faces_offered) + " (cut short, or malformed)");
  if (importer.degenerate_faces > 0 && !is_obj)  // ScanObjExtras notes the OBJ's
    Note(path, "dropped " + std::to_string(importer.degenerate_faces) +
                   " degenerate faces (fewer than three distinct vertices)");
  if (ext == ".ply")
    for (const auto& t : ReadPlyTristrips(path, importer.positions.size()))
      importer.add_face({OpenMesh::VertexHandle(static_cast<int>(t[0])),
                         OpenMesh::VertexHandle(static_cast<int>(t[1])),
                         OpenMesh::VertexHandle(static_cast<int>(t[2]))});

  PolyMesh mesh;
  mesh.positions = std::move(importer.positions);
  const bool face_uvs = importer.has_corner_uvs;
  const bool vertex_uvs = !face_uvs && importer.has_vertex_uvs;
  UvTable uv_table;
  if (face_uvs || vertex_uvs) {
    mesh.face_uvs.reserve(importer.face_vertices.size());
    for (std::size_t c = 0; c < importer.face_vertices.size(); ++c)
      mesh.face_uvs.push_back(uv_table.Index(
          face_uvs ? importer.corner_uvs[c] : importer.vertex_uvs[importer.face_vertices[c]]));
  }
  mesh.uvs = std::move(uv_table.uvs());
  mesh.face_sizes = std::move(importer.face_sizes);
  mesh.face_vertices = std::move(importer.face_vertices);

  if (is_obj) {
    if (mesh.face_count() != extras.face_material.size() ||
        mesh.positions.size() != extras.vertex_count)
      Fail(path, "OpenMesh read " + std::to_string(mesh.face_count()) + " faces and " +
                     std::to_string(mesh.positions.size()) + " vertices where the file has " +
                     std::to_string(extras.face_material.size()) + " and " +
                     std::to_string(extras.vertex_count) + "; usemtl cannot be matched");
    mesh.creases = std::move(extras.creases);
    mesh.corners = std::move(extras.corners);
    AssignObjMaterials(path, extras, mesh);
  }
  return mesh;
}

}  // namespace svolod::baker::import
