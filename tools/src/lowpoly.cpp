// svolod lowpoly IN -o OUT.obj (--ratio R | --triangles N | --bytes B) [--subdiv auto|N] [--json]:
// the low-poly LOD a user would pick instead of an SVO (baker/simplify.h), simplified from the
// tessellated, displaced surface. --bytes aims at the memory render reports for it
// (triangle_bytes: arrays plus Embree's BVH, measured by building it), so that "the same memory"
// means the same thing in every comparison. Writes OUT.obj and OUT.mtl together, or neither.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "exit_codes.h"
#include "output_paths.h"
#include "scene_input.h"
#include "staged_outputs.h"
#include "svolod/baker/error.h"
#include "svolod/baker/import.h"
#include "svolod/baker/memory_budget.h"
#include "svolod/baker/simplify.h"
#include "svolod/baker/tessellate.h"
#include "svolod/baker/texture_cache.h"
#include "svolod/baker/write_obj.h"
#include "svolod/format/atomic_file.h"

namespace svolod::tools {
namespace {

// The bake's default: micro-edges of half a voxel at vres 256 (bake --vres's default), the surface
// a default bake samples.
constexpr float kAutoVoxelsAcross = 256;

baker::TriangleMesh TessellatedSurface(const std::string& input, int subdiv, int* level,
                                       std::string* warning) {
  const baker::PolyMesh cage = baker::ImportMesh(input);
  const Box3f b = baker::ComputeBounds(cage.positions);
  const float extent = MaxComponent(b.Diagonal());
  baker::TessellateOptions tess;
  tess.allow_nonmanifold = true;
  if (subdiv >= 0) {
    tess.level = tess.max_level = subdiv;
  } else {
    tess.target_edge_length = 0.5f * extent / kAutoVoxelsAcross;
  }
  baker::TessellateReport report;
  baker::TextureCache textures;  // displacement: the surface the renderer and the baker see
  baker::TriangleMesh mesh = baker::Tessellate(cage, tess, &textures, &report);
  *level = report.level;
  *warning = report.warning;
  return mesh;
}

// The simplification whose rendered bytes are closest to `bytes` from below. The bytes are not
// monotone in meshoptimizer's target count: it lands on counts of its own, its fallbacks take
// over where locked borders stall it (foliage, small parts: SimplifyMesh), and Embree's BVHs of
// two meshes of one count differ. So the search brackets the target, then probes above the
// bracket.
class BytesSearch {
 public:
  BytesSearch(const baker::TriangleMesh& mesh, std::uint64_t bytes) : mesh_(mesh), bytes_(bytes) {}

  baker::TriangleMesh Run(baker::SimplifyReport* report, std::uint64_t* measured) {
    Bracket();
    ProbeAboveBracket();
    *report = best_report_;
    *measured = best_bytes_;
    return std::move(best_);
  }

 private:
  bool CloseEnough() const {
    return best_bytes_ <= bytes_ &&
           static_cast<double>(best_bytes_) >= 0.98 * static_cast<double>(bytes_);
  }

  // Simplifies to `target` triangles and keeps the result if it is the largest that fits, or,
  // while nothing fits, the smallest.
  std::uint64_t Try(std::size_t target) {
    baker::SimplifyOptions o;
    o.target_triangles = target;
    baker::SimplifyReport r;
    baker::TriangleMesh candidate = baker::SimplifyMesh(mesh_, o, &r);
    const std::uint64_t got = RenderedTriangleBytes(candidate);
    const bool better =
        best_.triangles.empty() || (got <= bytes_ ? got > best_bytes_ || best_bytes_ > bytes_
                                                  : best_bytes_ > bytes_ && got < best_bytes_);
    if (better) {
      best_ = std::move(candidate);
      best_report_ = r;
      best_bytes_ = got;
    }
    return got;
  }

  // A first guess from the full mesh's bytes per triangle, then the secant step while nothing is
  // too large, and bisection between the largest count that fits and the smallest that does not.
  void Bracket() {
    const std::size_t n = mesh_.triangles.size();
    const double per_triangle = static_cast<double>(RenderedTriangleBytes(mesh_)) /
                                static_cast<double>(std::max<std::size_t>(1, n));
    std::size_t target = static_cast<std::size_t>(static_cast<double>(bytes_) / per_triangle);
    for (int step = 0; step < 10; ++step) {
      target = std::clamp<std::size_t>(target, 1, n);
      const std::uint64_t got = Try(target);
      if (got <= bytes_) {
        fits_ = std::max(fits_, target);
        if (CloseEnough() || target >= n) return;
      } else {
        too_many_ = std::min(too_many_, target);
      }
      const std::size_t next =
          too_many_ > n
              ? static_cast<std::size_t>(static_cast<double>(target) * static_cast<double>(bytes_) /
                                         static_cast<double>(std::max<std::uint64_t>(1, got)))
              : (fits_ + too_many_) / 2;
      if (next == target || (too_many_ <= n && too_many_ - fits_ <= 1)) return;
      target = next;
    }
  }

  // Counts a little above the smallest that did not fit can fit again (another sloppy grid,
  // another BVH): eight of them, up to an eighth above it.
  void ProbeAboveBracket() {
    const std::size_t n = mesh_.triangles.size();
    if (CloseEnough() || too_many_ > n) return;
    const std::size_t stride = std::max<std::size_t>(1, too_many_ / 64);
    for (std::size_t target = too_many_ + stride; target <= std::min(n, too_many_ + 8 * stride);
         target += stride) {
      Try(target);
      if (CloseEnough()) return;
    }
  }

  const baker::TriangleMesh& mesh_;
  const std::uint64_t bytes_;
  std::size_t fits_ = 0, too_many_ = SIZE_MAX;
  baker::TriangleMesh best_;
  baker::SimplifyReport best_report_;
  std::uint64_t best_bytes_ = 0;
};

}  // namespace

Command RegisterLowpoly(CLI::App& app) {
  struct Options {
    std::string input, output, subdiv = "auto";
    double ratio = 0;
    std::size_t triangles = 0;
    std::uint64_t bytes = 0;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "lowpoly", "The low-poly LOD (meshoptimizer) of a mesh, the baseline an SVO must beat");
  sub->add_option("input", o->input, "a mesh (OBJ, PLY, OFF, STL, glTF, Draco)")->required();
  sub->add_option("-o,--output", o->output, "the low-poly OBJ (its MTL is written beside it)")
      ->required();
  auto* ratio = sub->add_option("--ratio", o->ratio, "keep this fraction of the triangles")
                    ->check(CLI::Range(0.0, 1.0));
  auto* triangles = sub->add_option("--triangles", o->triangles, "keep this many triangles")
                        ->check(CLI::PositiveNumber);
  auto* bytes =
      sub->add_option("--bytes", o->bytes, "the memory render would report for it (triangle_bytes)")
          ->check(CLI::PositiveNumber);
  ratio->excludes(triangles)->excludes(bytes);
  triangles->excludes(bytes);
  sub->add_option("--subdiv", o->subdiv,
                  "the surface simplified: subdivision level, or auto (default): half a voxel "
                  "at vres 256, as a default bake")
      ->check(SubdivLevelValidator());
  sub->add_flag("--json", o->json, "print one JSON object");
  return {
      sub, [o, ratio, triangles, bytes]() -> int {
        if (!*ratio && !*triangles && !*bytes) {
          PrintError("lowpoly needs one of --ratio, --triangles or --bytes");
          return kExitBadInput;
        }
        const std::optional<int> subdiv = ParseSubdivLevel(o->subdiv);  // checked by CLI11
        std::filesystem::path obj = o->output, mtl = o->output;
        mtl.replace_extension(".mtl");
        std::string problem = obj.extension() != ".obj"
                                  ? o->output + ": the low-poly is written as .obj"
                                  : OutputProblem(obj, {o->input}, {mtl});
        if (problem.empty()) problem = OutputProblem(mtl, {o->input}, {obj});
        if (!problem.empty()) {
          PrintError(problem.c_str());
          return kExitBadInput;
        }
        int level = 0;
        std::string warning;
        const baker::TriangleMesh full = TessellatedSurface(o->input, *subdiv, &level, &warning);
        if (!warning.empty())
          std::fprintf(stderr, "svolod: warning: %s: %s\n", o->input.c_str(), warning.c_str());
        baker::SimplifyReport report;
        baker::TriangleMesh low;
        std::uint64_t measured = 0;
        if (*bytes) {
          low = BytesSearch(full, o->bytes).Run(&report, &measured);
        } else {
          baker::SimplifyOptions s;
          s.target_triangles =
              *triangles ? o->triangles
                         : static_cast<std::size_t>(
                               std::llround(o->ratio * static_cast<double>(full.triangles.size())));
          low = baker::SimplifyMesh(full, s, &report);
          measured = RenderedTriangleBytes(low);
        }
        if (low.triangles.empty()) {
          PrintError((o->input + ": nothing is left at this target (no triangles)").c_str());
          return kExitBadInput;
        }
        const bool over_budget = *bytes && measured > o->bytes;
        if (over_budget)
          std::fprintf(stderr,
                       "svolod: warning: %s: the smallest simplification takes %llu bytes, more "
                       "than --bytes %llu\n",
                       o->input.c_str(), static_cast<unsigned long long>(measured),
                       static_cast<unsigned long long>(o->bytes));
        StagedOutputs outputs;
        const std::string obj_text = baker::ObjText(low, mtl.filename().string());
        const std::string mtl_text = baker::MtlText(low.materials);
        for (const auto& [path, text] : {std::pair{obj, &obj_text}, std::pair{mtl, &mtl_text}})
          outputs.Stage(path, [text](const std::filesystem::path& temporary) {
            format::WriteFileAtomically(temporary, *text);
          });
        outputs.Commit();
        const nlohmann::json j = {{"input", o->input},
                                  {"output", obj.string()},
                                  {"subdiv_level", level},
                                  {"triangles_in", report.triangles_in},
                                  {"triangles", report.triangles_out},
                                  {"relative_error", report.relative_error},
                                  {"error", report.error},
                                  {"sloppy_materials", report.sloppy_materials},
                                  {"triangle_bytes", measured},
                                  {"over_budget", over_budget}};
        if (o->json)
          std::printf("%s\n", j.dump().c_str());
        else
          std::printf(
              "lowpoly %s -> %s: %zu -> %zu triangles (level %d), error %.3g (%.3g of "
              "the extent), %s as triangles\n",
              o->input.c_str(), obj.string().c_str(), report.triangles_in, report.triangles_out,
              level, static_cast<double>(report.error), static_cast<double>(report.relative_error),
              baker::FormatBytes(measured).c_str());
        return kExitOk;
      }};
}

}  // namespace svolod::tools
