// ValidateCage: everything OpenSubdiv would read out of bounds, checked before a refiner exists.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "svolod/baker/error.h"
#include "svolod/baker/tessellate.h"

namespace svolod::baker {

namespace {

[[noreturn]] void Fail(const PolyMesh& cage, const std::string& problem) {
  throw InputError(cage.source + ": " + problem);
}

bool Finite(float x) {
  return std::isfinite(x);
}

}  // namespace

void ValidateCage(const PolyMesh& cage) {
  // Far::Index is int: every count OpenSubdiv sees must fit.
  constexpr std::uint64_t kMaxIndex = static_cast<std::uint64_t>(std::numeric_limits<int>::max());
  const std::size_t faces = cage.face_count();
  if (faces == 0) Fail(cage, "mesh has no faces");
  if (cage.positions.size() > kMaxIndex) Fail(cage, "too many vertices for OpenSubdiv");
  if (faces > kMaxIndex) Fail(cage, "too many faces for OpenSubdiv");

  std::uint64_t corners = 0;
  for (std::size_t f = 0; f < faces; ++f) {
    if (cage.face_sizes[f] < 3)
      Fail(cage, "face " + std::to_string(f) + " has " + std::to_string(cage.face_sizes[f]) +
                     " vertices (at least 3 needed)");
    corners += cage.face_sizes[f];
  }
  if (corners > kMaxIndex) Fail(cage, "too many face corners for OpenSubdiv");
  if (corners != cage.face_vertices.size())
    Fail(cage, "face sizes add up to " + std::to_string(corners) + " corners but " +
                   std::to_string(cage.face_vertices.size()) + " vertex indices are given");

  const std::size_t nv = cage.positions.size();
  for (std::size_t i = 0; i < cage.face_vertices.size(); ++i)
    if (cage.face_vertices[i] >= nv)
      Fail(cage, "vertex index " + std::to_string(cage.face_vertices[i]) + " at face corner " +
                     std::to_string(i) + " is out of range (" + std::to_string(nv) + " vertices)");
  for (std::size_t v = 0; v < nv; ++v)
    for (int a = 0; a < 3; ++a)
      if (!Finite(cage.positions[v][a]))
        Fail(cage, "vertex " + std::to_string(v) + " has a non-finite position");

  if (!cage.face_uvs.empty()) {
    if (cage.face_uvs.size() != cage.face_vertices.size())
      Fail(cage, std::to_string(cage.face_uvs.size()) + " UV indices for " +
                     std::to_string(cage.face_vertices.size()) + " face corners");
    if (cage.uvs.size() > kMaxIndex) Fail(cage, "too many UVs for OpenSubdiv");
    for (std::size_t i = 0; i < cage.face_uvs.size(); ++i)
      if (cage.face_uvs[i] >= cage.uvs.size())
        Fail(cage, "UV index " + std::to_string(cage.face_uvs[i]) + " at face corner " +
                       std::to_string(i) + " is out of range (" + std::to_string(cage.uvs.size()) +
                       " UVs)");
    for (std::size_t t = 0; t < cage.uvs.size(); ++t)
      if (!Finite(cage.uvs[t][0]) || !Finite(cage.uvs[t][1]))
        Fail(cage, "UV " + std::to_string(t) + " is not finite");
  }

  if (cage.materials.empty()) Fail(cage, "mesh has no materials");
  if (!cage.face_materials.empty()) {
    if (cage.face_materials.size() != faces)
      Fail(cage, std::to_string(cage.face_materials.size()) + " face materials for " +
                     std::to_string(faces) + " faces");
    for (std::size_t f = 0; f < faces; ++f)
      if (cage.face_materials[f] >= cage.materials.size())
        Fail(cage, "material " + std::to_string(cage.face_materials[f]) + " of face " +
                       std::to_string(f) + " is out of range (" +
                       std::to_string(cage.materials.size()) + " materials)");
  }

  if (cage.creases.size() > kMaxIndex || cage.corners.size() > kMaxIndex)
    Fail(cage, "too many creases or corners for OpenSubdiv");
  for (std::size_t i = 0; i < cage.creases.size(); ++i) {
    const Crease& c = cage.creases[i];
    if (c.v0 >= nv || c.v1 >= nv)
      Fail(cage, "crease " + std::to_string(i) + " names vertex " +
                     std::to_string(c.v0 >= nv ? c.v0 : c.v1) + ", out of range (" +
                     std::to_string(nv) + " vertices)");
    if (!Finite(c.sharpness) || c.sharpness < 0)
      Fail(cage, "crease " + std::to_string(i) + " has a negative or non-finite sharpness");
  }
  for (std::size_t i = 0; i < cage.corners.size(); ++i) {
    const Corner& c = cage.corners[i];
    if (c.v >= nv)
      Fail(cage, "corner " + std::to_string(i) + " names vertex " + std::to_string(c.v) +
                     ", out of range (" + std::to_string(nv) + " vertices)");
    if (!Finite(c.sharpness) || c.sharpness < 0)
      Fail(cage, "corner " + std::to_string(i) + " has a negative or non-finite sharpness");
  }
}

}  // namespace svolod::baker
