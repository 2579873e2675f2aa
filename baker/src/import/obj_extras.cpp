// The light OBJ scan for what OpenMesh's OBJ reader ignores: OpenSubdiv's crease and corner tags,
// usemtl per face and mtllib. Faces are matched to OpenMesh's by order: OpenMesh reads all "v"
// lines first and then adds faces in file order, dropping only faces with fewer than 3 distinct
// vertex indices (OBJReader.cc, remove_duplicated_vertices) or with invalid ones, which this scan
// refuses. The scan applies the same rule, and import_openmesh.cpp checks that the counts agree.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>

#include "import_internal.h"
#include "svolod/format/limits.h"

namespace svolod::baker::import {
namespace {

class Scanner {
 public:
  explicit Scanner(const std::filesystem::path& path) : path_(path) {}

  ObjExtras Run() {
    ForEachStatement(path_, [&](std::size_t line, std::string_view keyword, std::string_view rest) {
      line_number_ = line;
      if (keyword == "v")
        ScanVertex(rest);
      else if (keyword == "f")
        ScanFace(rest);
      else if (keyword == "usemtl")
        UseMaterial(std::string(Trim(rest)));
      else if (keyword == "mtllib")
        AddMaterialLibraries(Trim(rest));
      else if (keyword == "t")
        ScanTag(rest);
    });
    // Forward references are legal for OpenMesh (it reads every "v" first), so positive indices
    // are checked once the vertex count is known.
    if (max_vertex_index_ >= static_cast<long long>(extras_.vertex_count))
      FailAt(max_vertex_line_, "face vertex index " + std::to_string(max_vertex_index_ + 1) +
                                   " out of range (the file has " +
                                   std::to_string(extras_.vertex_count) + " vertices)");
    CheckTagIndices();
    if (dropped_faces_ > 0)
      Note(path_,
           std::to_string(dropped_faces_) + " face(s) with fewer than 3 distinct vertices dropped");
    return std::move(extras_);
  }

 private:
  [[noreturn]] void FailAt(std::size_t line, const std::string& problem) const {
    Fail(path_, "line " + std::to_string(line) + ": " + problem);
  }

  void ScanVertex(std::string_view rest) {
    for (int axis = 0; axis < 3; ++axis) {
      float value = 0;
      const std::string_view token = NextToken(rest);
      if (!ParseNumber(token, value)) FailAt(line_number_, "malformed vertex");
      // Named here: OpenMesh drops such a vertex line, and the faces after it then miscount.
      if (!std::isfinite(value) || std::abs(value) > format::kMaxCoordinate)
        FailAt(line_number_,
               "vertex coordinate '" + std::string(token) + "' is not a finite number within 1e15");
    }
    ++extras_.vertex_count;
  }

  void ScanFace(std::string_view rest) {
    std::vector<long long> indices;
    for (std::string_view corner = NextToken(rest); !corner.empty(); corner = NextToken(rest)) {
      long long value = 0;
      if (!ParseNumber(corner.substr(0, corner.find('/')), value) || value == 0)
        FailAt(line_number_, "malformed face corner '" + std::string(corner) + "'");
      if (value < 0) {  // relative to the vertices read so far
        value += static_cast<long long>(extras_.vertex_count);
        if (value < 0) FailAt(line_number_, "face vertex index before the first vertex");
      } else {
        value -= 1;
        if (value > max_vertex_index_) max_vertex_index_ = value, max_vertex_line_ = line_number_;
      }
      indices.push_back(value);
    }
    std::sort(indices.begin(), indices.end());
    const auto distinct = std::unique(indices.begin(), indices.end()) - indices.begin();
    if (distinct < 3) {
      ++dropped_faces_;
      return;
    }
    extras_.face_material.push_back(current_material_);
  }

  void UseMaterial(const std::string& name) {
    auto& names = extras_.material_names;
    const auto found = std::find(names.begin(), names.end(), name);
    current_material_ = static_cast<std::uint32_t>(found - names.begin());
    if (found == names.end()) names.push_back(name);
  }

  void AddMaterialLibraries(std::string_view rest) {
    const std::filesystem::path dir = path_.parent_path();
    // The format separates file names by blanks, but exporters write names with spaces too:
    // take the whole rest of the line when it names a file.
    if (std::filesystem::is_regular_file(dir / std::string(rest))) {
      extras_.material_libraries.push_back(dir / std::string(rest));
      return;
    }
    for (std::string_view name = NextToken(rest); !name.empty(); name = NextToken(rest))
      extras_.material_libraries.push_back(dir / std::string(name));
  }

  // "t <name> <nint>/<nfloat>/<nstring> ints... floats... strings...", as OpenSubdiv's
  // regression/common/shape_utils.cpp writes and reads it.
  void ScanTag(std::string_view rest) {
    const std::string name(NextToken(rest));
    const std::string_view counts = NextToken(rest);
    std::size_t count[3] = {0, 0, 0};
    std::string_view remaining = counts;
    for (int k = 0; k < 3; ++k) {
      const auto slash = remaining.find('/');
      if (!ParseNumber(remaining.substr(0, slash), count[k]) || (k < 2 && slash == remaining.npos))
        FailAt(line_number_, "malformed tag counts '" + std::string(counts) + "'");
      remaining = slash == remaining.npos ? std::string_view{} : remaining.substr(slash + 1);
    }
    // The values follow on this line, at least a character each: a count beyond that is a
    // corrupt tag, not an allocation to attempt (2^64 - 1 threw bad_alloc, 2e9 took 16 GB).
    if (count[0] > rest.size() || count[1] > rest.size() || count[2] > rest.size())
      FailAt(line_number_,
             "tag counts '" + std::string(counts) + "' exceed the values on the line");
    std::vector<long long> ints(count[0]);
    std::vector<float> floats(count[1]);
    for (auto& value : ints)
      if (!ParseNumber(NextToken(rest), value)) FailAt(line_number_, "malformed tag integer");
    for (auto& value : floats)
      if (!ParseNumber(NextToken(rest), value)) FailAt(line_number_, "malformed tag float");

    const auto sharpness = [&](std::size_t k) {
      if (floats.empty()) FailAt(line_number_, "'" + name + "' tag without sharpness");
      return std::max(0.0f, floats[floats.size() > 1 ? std::min(k, floats.size() - 1) : 0]);
    };
    if (name == "crease") {
      // Consecutive pairs are edges (OpenSubdiv's far_utils.h), each with its own sharpness when
      // there are several.
      if (ints.size() % 2 != 0) FailAt(line_number_, "crease tag with an odd vertex count");
      for (std::size_t k = 0; k + 1 < ints.size(); k += 2) {
        CheckTagVertex(ints[k]);
        CheckTagVertex(ints[k + 1]);
        extras_.creases.push_back({static_cast<std::uint32_t>(ints[k]),
                                   static_cast<std::uint32_t>(ints[k + 1]), sharpness(k / 2)});
        tag_lines_.push_back(line_number_);
      }
    } else if (name == "corner") {
      for (std::size_t k = 0; k < ints.size(); ++k) {
        CheckTagVertex(ints[k]);
        extras_.corners.push_back({static_cast<std::uint32_t>(ints[k]), sharpness(k)});
        corner_lines_.push_back(line_number_);
      }
    } else if (name != "interpolateboundary") {
      // interpolateboundary 2 (edge only) is what the tessellator uses anyway.
      Note(path_, "line " + std::to_string(line_number_) + ": tag '" + name + "' ignored");
    }
  }

  void CheckTagVertex(long long v) const {
    if (v < 0 || v > 0xfffffffeLL) FailAt(line_number_, "tag vertex index out of range");
  }

  void CheckTagIndices() const {
    for (std::size_t k = 0; k < extras_.creases.size(); ++k)
      if (std::max(extras_.creases[k].v0, extras_.creases[k].v1) >= extras_.vertex_count)
        FailAt(tag_lines_[k], "crease vertex index out of range (0-based, " +
                                  std::to_string(extras_.vertex_count) + " vertices)");
    for (std::size_t k = 0; k < extras_.corners.size(); ++k)
      if (extras_.corners[k].v >= extras_.vertex_count)
        FailAt(corner_lines_[k], "corner vertex index out of range (0-based, " +
                                     std::to_string(extras_.vertex_count) + " vertices)");
  }

  const std::filesystem::path& path_;
  ObjExtras extras_;
  std::size_t line_number_ = 0;
  long long max_vertex_index_ = -1;
  std::size_t max_vertex_line_ = 0;
  std::size_t dropped_faces_ = 0;
  std::uint32_t current_material_ = ObjExtras::kNoMaterial;
  std::vector<std::size_t> tag_lines_, corner_lines_;
};

}  // namespace

ObjExtras ScanObjExtras(const std::filesystem::path& path) {
  return Scanner(path).Run();
}

}  // namespace svolod::baker::import
