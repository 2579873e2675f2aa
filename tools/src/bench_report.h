// The report of `svolod bench`: results.csv (one row per asset, size and method), gnuplot charts
// (LOD error against memory and against render time per asset, bake time against vres) and
// report.md, which says per asset and size which of svolod and the low-poly of the same memory
// wins, and by how much.
#pragma once

#include <cstdint>
#include <deque>
#include <filesystem>
#include <string>
#include <vector>

#include "svolod/tools/stability.h"

namespace svolod::tools {

struct BenchRow {
  std::string asset;
  int size_px = 0;
  std::string method;
  std::uint64_t memory_bytes = 0, triangle_bytes = 0, svo_bytes = 0;
  // sRGB RMSE against the reference (the full mesh, other random numbers), over the image and
  // over the asset's pixels; the noise floor (the full mesh against the reference); the LOD
  // error, sqrt(rmse^2 - floor^2).
  double lod_error = 0, lod_error_object = 0, rmse = 0, rmse_object = 0;
  double noise_floor = 0, noise_floor_object = 0;
  std::size_t object_pixels = 0;
  double render_s = 0, bake_s = 0;
  std::uint32_t vres = 0;
  // The lod row: what its group rendered as (svo, lowpoly or triangles; GroupKindName).
  std::string kind;
};

// The paper's Table 1 with our figures: bytes by component of a 64^3 bake, per distribution.
struct Table1Row {
  std::string distribution;
  std::uint64_t voxels = 0, inner_nodes = 0;
  double nodes_per_inner_node = 0;  // the paper counts its links per node
  double geometry = 0, normals = 0, inner_attributes = 0, total = 0;  // bytes per voxel
  double file_kb = 0;
  double bake_s = 0;
};

// The paper's Table 2 with our figures: the example city's lambda sweep.
struct Table2Row {
  double lambda = 0;
  std::size_t groups = 0;
  std::uint64_t triangles_replaced = 0, geometry_bytes = 0, material_bytes = 0;
  double bake_s = 0, render_s = 0, rmse = 0, lod_error = 0;
};

// The paper's Figure 5 with our figures: the mean normal JSD of each method against the densely
// displaced mesh, and where its heat map and render are (relative to the report).
struct Figure5Row {
  std::string method;
  double mean_jsd = 0, mean_jsd_floor = 0;
  std::string heat_map, render;
};

struct PaperTables {
  std::vector<Table1Row> table1;
  std::string table1_asset;
  std::vector<Table2Row> table2;
  std::string table2_setup;  // the city, image size and spp
  std::vector<Figure5Row> figure5;
  std::string figure5_setup;  // the asset and size
  std::vector<StabilityCase> stability;
  std::string figure4;  // the image of Figure 4's histograms, relative to the report; "" for none
};

// Writes DIR/results.csv, DIR/report.md and, when gnuplot is installed, DIR/charts/*.png.
void WriteBenchReport(const std::filesystem::path& dir, const std::deque<BenchRow>& rows,
                      const PaperTables& tables, int spp);

}  // namespace svolod::tools
