// svolod bake INPUT -o OUT.svo [options]: one bake job (baker/bake.h). Exit 0 on success, 2 on bad
// input (one line naming the file and the problem), 3 when the output cannot be written; the
// output is never half-written. --json prints one summary object for farm jobs.
#include <oneapi/tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "commands.h"
#include "exit_codes.h"
#include "output_paths.h"
#include "progress.h"
#include "svo_report.h"
#include "svolod/baker/bake.h"
#include "svolod/baker/error.h"
#include "svolod/baker/memory_budget.h"
#include "svolod/format/error.h"
#include "svolod/format/reader.h"

namespace svolod::tools {

namespace {

using nlohmann::json;

json Summary(const baker::BakeOptions& o, const baker::BakeSummary& s, double total_s) {
  const format::SvoFile file = format::SvoFile::Open(o.output);
  const json report = SvoReport(file, false);
  return {
      {"input", o.input.string()},
      {"output", o.output.string()},
      {"vres", s.vres},
      {"distribution", report["distribution"]},
      {"subdiv_level", s.subdiv_level},
      {"subdiv_scheme", s.subdiv_scheme},
      {"cage_faces", s.cage_faces},
      {"triangles", s.triangles},
      {"mesh_bytes", s.mesh_bytes},
      {"sample_bytes", s.sample_bytes},
      {"rays", s.rays},
      {"samples", s.samples},
      {"samples_per_second", s.rays_s > 0 ? static_cast<double>(s.samples) / s.rays_s : 0.0},
      {"voxels", s.voxels},
      {"inner_nodes", s.inner_nodes},
      {"brdf",
       {{"entries", s.brdf.entries},
        {"distinct_sets", s.brdf.distinct_sets},
        {"cluster_bits", s.brdf.bits},
        {"rms_error", s.brdf.rms_error},
        {"max_error", s.brdf.max_error}}},
      {"time",
       {{"load_s", s.load_s},
        {"tessellate_s", s.tessellate_s},
        {"bvh_s", s.bvh_s},
        {"rays_s", s.rays_s},
        {"filter_s", s.filter_s},
        {"write_s", s.write_s},
        {"total_s", total_s}}},
      {"peak_rss_bytes", baker::PeakRssBytes()},
      {"bytes", report["bytes"]},
      {"bytes_per_voxel", report["bytes_per_voxel"]},
      {"warnings", s.warnings},
  };
}

void PrintText(const json& j) {
  std::printf("baked %s -> %s\n", j["input"].get<std::string>().c_str(),
              j["output"].get<std::string>().c_str());
  std::printf("  tessellation  %s level %d: %zu cage faces -> %zu triangles\n",
              j["subdiv_scheme"].get<std::string>().c_str(), j["subdiv_level"].get<int>(),
              j["cage_faces"].get<std::size_t>(), j["triangles"].get<std::size_t>());
  std::printf("  sampling      %llu rays, %llu samples (%.3g samples/s)\n",
              j["rays"].get<unsigned long long>(), j["samples"].get<unsigned long long>(),
              j["samples_per_second"].get<double>());
  std::printf("  octree        vres %u, %llu voxels, %llu inner nodes, %s\n",
              j["vres"].get<unsigned>(), j["voxels"].get<unsigned long long>(),
              j["inner_nodes"].get<unsigned long long>(),
              j["distribution"].get<std::string>().c_str());
  std::printf("  brdf table    %zu entries (%zu distinct sets, rms error %.4f)\n",
              j["brdf"]["entries"].get<std::size_t>(),
              j["brdf"]["distinct_sets"].get<std::size_t>(), j["brdf"]["rms_error"].get<double>());
  std::printf(
      "  bytes/voxel   %.2f total (geometry %.2f, normals %.2f, nodes %.2f, inner %.2f)\n",
      j["bytes_per_voxel"]["total"].get<double>(), j["bytes_per_voxel"]["geometry"].get<double>(),
      j["bytes_per_voxel"]["normals"].get<double>(), j["bytes_per_voxel"]["nodes"].get<double>(),
      j["bytes_per_voxel"]["inner_attributes"].get<double>());
  const json& t = j["time"];
  std::printf(
      "  time          %.2f s (load %.2f, tessellate %.2f, bvh %.2f, rays %.2f, filter %.2f, "
      "write %.2f)\n",
      t["total_s"].get<double>(), t["load_s"].get<double>(), t["tessellate_s"].get<double>(),
      t["bvh_s"].get<double>(), t["rays_s"].get<double>(), t["filter_s"].get<double>(),
      t["write_s"].get<double>());
  std::printf("  peak memory   %.1f MiB resident\n",
              static_cast<double>(j["peak_rss_bytes"].get<std::uint64_t>()) / (1 << 20));
}

}  // namespace

Command RegisterBake(CLI::App& app) {
  struct Options {
    baker::BakeOptions bake;
    std::string input, output, distribution = "vmf", subdiv = "auto", sampling = "first-hit",
                               material;
    bool no_contours = false, json = false;
    int threads = 0;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("bake", "Bake a mesh into an .svo file");
  sub->add_option("input", o->input, "mesh: .obj .ply .off .stl .drc .gltf .glb")->required();
  sub->add_option("-o,--output", o->output, "the .svo file to write")->required();
  sub->add_option("--vres", o->bake.mesh.vres,
                  "voxels across the mesh's largest extent, any from 1 (default 256; the octree "
                  "pads its root cube to a power of two)");
  sub->add_option("--distribution", o->distribution, "normal distribution: vmf, ellipse, gauss")
      ->check(CLI::IsMember({"vmf", "ellipse", "gauss"}));
  sub->add_flag("--no-contours", o->no_contours, "voxels without contour planes (Figure 2)");
  sub->add_option("--subdiv", o->subdiv,
                  "subdivision level, or auto: micro-edges about half a voxel, never finer");
  sub->add_option("--max-subdiv", o->bake.max_subdiv_level, "cap for --subdiv auto (default 6)");
  sub->add_option("--displace", o->bake.displace_map, "scalar displacement map for every material");
  sub->add_option("--displace-scale", o->bake.displace_scale, "displacement = scale * map + bias");
  sub->add_option("--displace-bias", o->bake.displace_bias, "displacement = scale * map + bias");
  sub->add_option("--material", o->material, "JSON material file");
  sub->add_option("--samples-per-voxel", o->bake.mesh.samples_per_voxel,
                  "rays per voxel face, rounded up to a square (default 4)");
  sub->add_option("--sampling", o->sampling, "first-hit (the paper) or all-hits (cavities)")
      ->check(CLI::IsMember({"first-hit", "all-hits"}));
  sub->add_option("--seed", o->bake.mesh.seed, "ray jitter seed (default 0)");
  sub->add_flag("--allow-nonmanifold", o->bake.allow_nonmanifold,
                "bake a non-manifold cage untessellated instead of refusing it");
  sub->add_option("--threads", o->threads, "worker threads (default: all cores)");
  sub->add_flag("--json", o->json, "print one JSON summary on stdout");

  return {
      sub, [o]() -> int {
        const auto start = std::chrono::steady_clock::now();
        baker::BakeOptions& b = o->bake;
        b.input = o->input;
        b.output = o->output;
        b.material_file = o->material;
        b.mesh.contours = !o->no_contours;
        format::ParseDistribution(o->distribution, &b.mesh.distribution);
        baker::ParseSamplingMode(o->sampling, &b.mesh.sampling);  // checked by CLI11 above
        if (o->subdiv != "auto") {
          try {
            std::size_t used = 0;
            b.subdiv_level = std::stoi(o->subdiv, &used);
            if (used != o->subdiv.size() || b.subdiv_level < 0) throw std::invalid_argument("");
          } catch (const std::exception&) {
            PrintError(("--subdiv must be auto or a level >= 0, not '" + o->subdiv + "'").c_str());
            return kExitBadInput;
          }
        }
        if (const std::string problem =
                OutputProblem(o->output, {o->input, o->material, b.displace_map});
            !problem.empty()) {
          PrintError(problem.c_str());
          return kExitBadInput;
        }
        std::optional<oneapi::tbb::global_control> threads;
        if (o->threads > 0)
          threads.emplace(oneapi::tbb::global_control::max_allowed_parallelism,
                          static_cast<std::size_t>(o->threads));
        ProgressBar bar;
        try {
          const baker::BakeSummary s =
              baker::Bake(b, [&](const char* stage, double f) { bar.Update(stage, f); });
          bar.Finish();
          const double total =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          const json summary = Summary(b, s, total);
          for (const std::string& w : s.warnings)
            std::fprintf(stderr, "svolod: warning: %s\n", w.c_str());
          if (o->json)
            std::printf("%s\n", summary.dump(2).c_str());
          else
            PrintText(summary);
          return kExitOk;
        } catch (const baker::InputError& e) {
          bar.Finish();
          PrintError(e.what());
          return kExitBadInput;
        } catch (const format::FormatError& e) {
          bar.Finish();
          PrintError(e.what());
          return kExitBadInput;
        } catch (const format::IoError& e) {
          bar.Finish();
          PrintError(e.what());
          return kExitIoError;
        }
      }};
}

}  // namespace svolod::tools
