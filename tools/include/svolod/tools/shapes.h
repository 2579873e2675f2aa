// Procedural triangle meshes for the tests, the benchmarks and the stability suite
// (counter-clockwise, outward).
#pragma once

#include <filesystem>
#include <functional>

#include "svolod/baker/mesh.h"
#include "svolod/baker/sample.h"
#include "svolod/format/records.h"

namespace svolod::tools {

// An axis-aligned box [lo, hi], 12 triangles. inward = true flips the winding (a cavity wall).
baker::TriangleMesh Box(Vec3f lo, Vec3f hi, bool inward = false);
// A UV sphere of `rings` x `segments` quads (split into triangles) with smooth normals and UVs.
baker::TriangleMesh UvSphere(float radius, int rings, int segments);
// The square [-1, 1]^2 in the plane z = 0, facing +z: two triangles with UVs from (0, 0) at
// (-1, -1) to (1, 1) at (1, 1), one material.
baker::TriangleMesh Square();
// An 8-bit greyscale PGM of width x height texels, value(x, y) in [0, 1] with y = 0 the top row.
void WriteGreyImage(const std::filesystem::path& path, int width, int height,
                    const std::function<float(int, int)>& value);
// Appends b to a (materials of b are appended too).
void Append(baker::TriangleMesh& a, const baker::TriangleMesh& b);

// Bakes a triangle mesh into `path` as `svolod bake` does after tessellation: six-axis samples,
// then the filtered octree, with the root cube [lo, lo + size]^3 at resolution 2^depth.
std::filesystem::path BakeTriangleMesh(
    const baker::TriangleMesh& mesh, std::uint32_t depth, float lo, float size,
    const std::filesystem::path& path, baker::SamplingMode mode = baker::SamplingMode::kFirstHit,
    bool contours = true, bool single_plane = false,
    format::Distribution distribution = format::Distribution::kVmf);

}  // namespace svolod::tools
