#include "bench_report.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "svolod/format/atomic_file.h"
#include "svolod/format/spec.h"

namespace svolod::tools {
namespace {

std::string Format(const char* format, auto... values) {
  char text[512];
  std::snprintf(text, sizeof text, format, values...);
  return text;
}

std::string Csv(const std::deque<BenchRow>& rows) {
  std::string out =
      "asset,size_px,method,memory_bytes,lod_error,lod_error_object,rmse,noise_floor,render_s,"
      "bake_s,triangle_bytes,svo_bytes,rmse_object,noise_floor_object,object_pixels,vres,kind\n";
  for (const BenchRow& r : rows)
    out += Format("%s,%d,%s,%llu,%.6f,%.6f,%.6f,%.6f,%.4f,%.3f,%llu,%llu,%.6f,%.6f,%zu,%u,%s\n",
                  r.asset.c_str(), r.size_px, r.method.c_str(),
                  static_cast<unsigned long long>(r.memory_bytes), r.lod_error, r.lod_error_object,
                  r.rmse, r.noise_floor, r.render_s, r.bake_s,
                  static_cast<unsigned long long>(r.triangle_bytes),
                  static_cast<unsigned long long>(r.svo_bytes), r.rmse_object, r.noise_floor_object,
                  r.object_pixels, r.vres, r.kind.c_str());
  return out;
}

const BenchRow* Find(const std::deque<BenchRow>& rows, const std::string& asset, int size,
                     const std::string& method) {
  for (const BenchRow& r : rows)
    if (r.asset == asset && r.size_px == size && r.method == method) return &r;
  return nullptr;
}

// svolod's row for an asset and size: its LOD where that replaced the triangles (as an SVO or a
// low-poly), else (keeping the full triangles does not count) the SVO at Eq. 1-2's vres.
const BenchRow* SvolodRow(const std::deque<BenchRow>& rows, const std::string& asset, int size) {
  const BenchRow* lod = Find(rows, asset, size, "lod");
  return lod && (lod->kind == "svo" || lod->kind == "lowpoly") ? lod
                                                               : Find(rows, asset, size, "svo_vmf");
}

// Per asset and size: svolod's row against the low-poly of the same memory, on the asset's own
// pixels; and the geometric means of the error and render time ratios over 32-128 px, the
// sizes the LOD's targets are set at (0 errors left out, ratios over 100 counted as 100).
std::string VerdictTable(const std::deque<BenchRow>& rows) {
  std::string out =
      "| asset | px | svolod | memory KiB | LOD error (object) | low-poly LOD error | error ratio "
      "| render time ratio | wins |\n| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | --- "
      "|\n";
  double log_error = 0, log_time = 0;
  int cells = 0;
  std::vector<std::pair<std::string, int>> keys;
  for (const BenchRow& r : rows)
    if (std::find(keys.begin(), keys.end(), std::pair(r.asset, r.size_px)) == keys.end())
      keys.emplace_back(r.asset, r.size_px);
  for (const auto& [asset, size] : keys) {
    const BenchRow* svo = SvolodRow(rows, asset, size);
    const BenchRow* low = Find(rows, asset, size, "lowpoly");
    if (!svo || !low) continue;
    const double error_ratio = svo->lod_error_object / std::max(low->lod_error_object, 1e-6);
    const double time_ratio = svo->render_s / std::max(low->render_s, 1e-6);
    if (size <= 128 && svo->lod_error_object > 0) {
      log_error += std::log(std::min(error_ratio, 100.0));
      log_time += std::log(time_ratio);
      ++cells;
    }
    const char* wins = error_ratio < 1 && time_ratio <= 1 ? "svolod"
                       : error_ratio < 1                  ? "svolod on error, low-poly on time"
                       : time_ratio <= 1                  ? "low-poly on error, svolod on time"
                                                          : "low-poly";
    // Past 100x the low-poly sits at the noise floor (often the full mesh itself, when the
    // LOD's memory holds all of it): the ratio only says "far worse".
    const std::string ratio = error_ratio > 100 ? ">100x" : Format("%.2fx", error_ratio);
    const std::string method = svo->method == "lod" ? "lod (" + svo->kind + ")" : svo->method;
    out += Format("| %s | %d | %s | %.1f | %.4f | %.4f | %s | %.2fx | %s |\n", asset.c_str(), size,
                  method.c_str(), static_cast<double>(svo->memory_bytes) / 1024,
                  svo->lod_error_object, low->lod_error_object, ratio.c_str(), time_ratio, wins);
  }
  if (cells > 0)
    out += Format(
        "\nGeometric mean over the %d cells of 32-128 px: error ratio %.2fx, render time "
        "ratio %.2fx.\n",
        cells, std::exp(log_error / cells), std::exp(log_time / cells));
  return out;
}

// gnuplot scripts for the charts; returns the markdown that embeds those it made.
std::string Charts(const std::filesystem::path& dir, const std::deque<BenchRow>& rows) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0)
    return "(gnuplot is not installed: no charts)\n";
  std::filesystem::create_directories(dir / "charts");
  std::set<std::string> assets, methods;
  for (const BenchRow& r : rows) assets.insert(r.asset), methods.insert(r.method);
  std::string script =
      "set terminal pngcairo size 720,480 noenhanced\nset datafile separator ','\nset grid\n"
      "set key outside right\nset logscale x\n";
  std::string markdown;
  for (const std::string& asset : assets) {
    // One data file per asset and method, the columns gnuplot reads.
    std::map<std::string, std::string> data;
    for (const BenchRow& r : rows)
      if (r.asset == asset)
        data[r.method] +=
            Format("%llu,%.6f,%.5f,%d\n", static_cast<unsigned long long>(r.memory_bytes),
                   r.lod_error_object, r.render_s, r.size_px);
    std::string plot_memory, plot_time;
    for (const auto& [method, text] : data) {
      const std::filesystem::path file = dir / "charts" / (asset + "." + method + ".csv");
      format::WriteFileAtomically(file, text);
      const std::string sep = plot_memory.empty() ? "plot " : ", ";
      plot_memory +=
          sep + "'" + file.string() + "' using 1:2 with linespoints title '" + method + "'";
      plot_time +=
          sep + "'" + file.string() + "' using 3:2 with linespoints title '" + method + "'";
    }
    script += "set title '" + asset +
              ": LOD error on its pixels against memory (32-256 px)'\n"
              "set xlabel 'memory (bytes)'\nset ylabel 'LOD error (sRGB RMSE, floor out)'\n"
              "set output '" +
              (dir / "charts" / (asset + "_error_vs_memory.png")).string() + "'\n" + plot_memory +
              "\n";
    script += "set title '" + asset +
              ": LOD error against render time'\nset xlabel 'render s'\n"
              "set output '" +
              (dir / "charts" / (asset + "_error_vs_time.png")).string() + "'\n" + plot_time + "\n";
    markdown += "![" + asset + " error vs memory](charts/" + asset + "_error_vs_memory.png)\n" +
                "![" + asset + " error vs time](charts/" + asset + "_error_vs_time.png)\n\n";
  }
  // Bake time against vres, every SVO bake of the run.
  std::string bakes;
  for (const BenchRow& r : rows)
    if (r.method.rfind("svo_", 0) == 0 && r.vres > 0)
      bakes += Format("%u,%.4f\n", r.vres, r.bake_s);
  if (!bakes.empty()) {
    format::WriteFileAtomically(dir / "charts" / "bakes.csv", bakes);
    script +=
        "set logscale y\nset title 'bake time against vres'\nset xlabel 'vres'\n"
        "set ylabel 'bake s'\nset output '" +
        (dir / "charts" / "bake_vs_vres.png").string() + "'\nplot '" +
        (dir / "charts" / "bakes.csv").string() + "' using 1:2 with points title 'bakes'\n";
    markdown += "![bake time against vres](charts/bake_vs_vres.png)\n";
  }
  format::WriteFileAtomically(dir / "charts" / "charts.gp", script);
  if (std::system(
          ("gnuplot '" + (dir / "charts" / "charts.gp").string() + "' 2>/dev/null").c_str()) != 0)
    return "(gnuplot failed on charts/charts.gp)\n";
  return markdown;
}

// The paper's Table 1 (bytes per voxel; KB for the T-Rex at 64^3) beside ours.
std::string Table1(const std::vector<Table1Row>& table, const std::string& asset) {
  if (table.empty()) return "";
  struct Paper {
    const char* distribution;
    double normal_bytes;
  };
  constexpr Paper paper[] = {{"vmf", 2}, {"ellipse", 6}, {"gauss", 12}};
  std::string out = "## The paper's Table 1: bytes per voxel at 64^3\n\n";
  // Ours from the format's own sizes, so that the sentence follows the format: a child mask and
  // an eighth of its group's link per inner node.
  using format::Distribution;
  const std::string ours =
      Format("(format %u.%u) %.1f B per inner node, %zu B of geometry and %zu/%zu/%zu B of normals",
             unsigned{format::kVersionMajor}, unsigned{format::kVersionMinor},
             1.0 + static_cast<double>(format::kNodeGroupLinkSize) / format::kNodeGroupSize,
             format::kGeometryRecordSize, format::DistributionRecordSize(Distribution::kVmf),
             format::DistributionRecordSize(Distribution::kEllipse),
             format::DistributionRecordSize(Distribution::kGauss));
  out += "Ours: " + asset +
         " baked at --vres 64; the paper's: the T-Rex of its Figure 2. The paper stores 4 B per "
         "inner node, 10 B of geometry and 2/6/12 B of normal distribution per voxel; ours " +
         ours +
         ", and adds the inner levels' attributes (the LOD filter's per-node geometry and "
         "normals), counted per leaf voxel.\n\n";
  out +=
      "| distribution | voxels | inner nodes | node links B/node (paper 4) | geometry B/voxel "
      "(paper 10) | normals B/voxel (paper) | inner attributes B/voxel | total B/voxel | file "
      "KB | bake s |\n| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const Table1Row& r : table) {
    double paper_normal = 0;
    for (const Paper& p : paper)
      if (r.distribution == p.distribution) paper_normal = p.normal_bytes;
    out +=
        Format("| %s | %llu | %llu | %.2f | %.2f | %.2f (%g) | %.2f | %.2f | %.1f | %.2f |\n",
               r.distribution.c_str(), static_cast<unsigned long long>(r.voxels),
               static_cast<unsigned long long>(r.inner_nodes), r.nodes_per_inner_node, r.geometry,
               r.normals, paper_normal, r.inner_attributes, r.total, r.file_kb, r.bake_s);
  }
  return out + "\n";
}

// The paper's Table 2 (its city at 700x700, 128 spp) beside our example city's sweep.
std::string Table2(const std::vector<Table2Row>& table, const std::string& setup) {
  if (table.empty()) return "";
  struct Paper {
    double lambda, rmse, geometry_gb, material_gb, render_s, build_s;
  };
  constexpr Paper paper[] = {{0, 0, 1.21, 3.53, 109.8, 0.0},
                             {1, 0.03, 0.46, 1.97, 113.2, 22.3},
                             {3, 0.08, 0.39, 1.25, 136.1, 28.1},
                             {5, 0.12, 0.38, 0.72, 162.4, 21.5}};
  std::string out = "## The paper's Table 2: the lambda sweep\n\n";
  out += "Ours: " + setup +
         "; RMSE (sRGB) against lambda 0, LOD error with the floor out. The paper's: its city at "
         "700x700, 128 spp (geometry and material memory relative to lambda 0 in brackets).\n\n";
  out +=
      "| lambda | groups | geometry MiB (% of lambda 0) | material KiB | bake s | render s (x "
      "lambda 0) | RMSE | LOD error | paper: RMSE, geometry %, material %, render x |\n"
      "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |\n";
  const Table2Row& base = table.front();
  for (const Table2Row& r : table) {
    std::string theirs = "-";
    for (const Paper& p : paper)
      if (p.lambda == r.lambda)
        theirs = Format("%.2f, %.0f%%, %.0f%%, %.2fx", p.rmse, 100 * p.geometry_gb / 1.21,
                        100 * p.material_gb / 3.53, p.render_s / 109.8);
    out += Format("| %g | %zu | %.1f (%.0f%%) | %.1f | %.1f | %.2f (%.2fx) | %.4f | %.4f | %s |\n",
                  r.lambda, r.groups, static_cast<double>(r.geometry_bytes) / 1048576,
                  100.0 * static_cast<double>(r.geometry_bytes) /
                      static_cast<double>(std::max<std::uint64_t>(1, base.geometry_bytes)),
                  static_cast<double>(r.material_bytes) / 1024, r.bake_s, r.render_s,
                  r.render_s / std::max(base.render_s, 1e-9), r.rmse, r.lod_error, theirs.c_str());
  }
  return out + "\n";
}

// The paper's Figure 5: the JSD heat maps (blue 0, red 1) and renders side by side.
std::string Figure5(const std::vector<Figure5Row>& figure, const std::string& setup) {
  if (figure.empty()) return "";
  std::string out = "## The paper's Figure 5: normal divergence\n\n";
  out += setup +
         ": per pixel, 512 camera rays into each method and the same rays into the ground truth "
         "(the mesh tessellated to quarter-pixel micro-edges); the Jensen-Shannon divergence of "
         "the histograms of the normals they find (misses in a cell of their own), in bits. The "
         "floor is the ground truth against itself with other rays. The paper: the low-poly has "
         "the highest JSD; ellipse and Gauss are close and below it.\n\n";
  out += "| method | mean JSD | floor |\n| --- | ---: | ---: |\n";
  for (const Figure5Row& r : figure)
    out += Format("| %s | %.4f | %.4f |\n", r.method.c_str(), r.mean_jsd, r.mean_jsd_floor);
  out += "\n|";
  for (const Figure5Row& r : figure) out += " " + r.method + " |";
  out += "\n|";
  for (std::size_t i = 0; i < figure.size(); ++i) out += " --- |";
  out += "\n|";
  for (const Figure5Row& r : figure) out += " ![](" + r.heat_map + ") |";
  out += "\n|";
  for (const Figure5Row& r : figure) out += " ![](" + r.render + ") |";
  return out + "\n\n";
}

// The stability suite (svolod/tools/stability.h), one row per failure mode.
std::string Stability(const std::vector<StabilityCase>& cases, const std::string& figure4) {
  if (cases.empty()) return "";
  std::string out =
      "## Stability where methods fail\n\nOne case per known failure mode; "
      "tests/test_stability.cpp asserts each criterion on the same scenes.\n\n"
      "| failure mode | criterion | measured | holds |\n| --- | --- | --- | --- |\n";
  for (const StabilityCase& c : cases) {
    std::string figures;
    for (const StabilityFigure& f : c.figures)
      figures += (figures.empty() ? "" : ", ") + f.name + Format(" %.4g", f.value);
    if (!c.detail.empty()) figures += " (" + c.detail + ")";
    out += "| " + c.failure_mode + " | " + c.criterion + " | " + figures + " | " +
           (c.passed ? "yes" : "**no**") + " |\n";
  }
  if (!figure4.empty())
    out +=
        "\nThe paper's Figure 4: tangent-plane histograms of grooved normals (input, then "
        "normals drawn from the fitted vMF, ellipse and Gauss; brightness the square root of "
        "the count). vMF is isotropic and cannot hold the grooves; ellipse and Gauss do.\n\n![](" +
        figure4 + ")\n";
  return out + "\n";
}

std::string StabilityCsv(const std::vector<StabilityCase>& cases) {
  std::string out = "failure_mode,figure,value,passed\n";
  for (const StabilityCase& c : cases)
    for (const StabilityFigure& f : c.figures)
      out +=
          "\"" + c.failure_mode + "\"," + f.name + Format(",%.6g,%d\n", f.value, c.passed ? 1 : 0);
  return out;
}

}  // namespace

void WriteBenchReport(const std::filesystem::path& dir, const std::deque<BenchRow>& rows,
                      const PaperTables& tables, int spp) {
  format::WriteFileAtomically(dir / "results.csv", Csv(rows));
  std::string md = "# svolod bench\n\n";
  md += Format("Each asset framed to N px (in a 2N x 2N image), %d spp, lit by a sky and a sun. ",
               spp);
  md +=
      "Errors are sRGB RMSE against the full mesh rendered with other random numbers, with the "
      "noise floor (each method's own noise, from a second render with other random numbers, "
      "and the reference's) taken out in quadrature, over the asset's own "
      "pixels (and whatever a method adds around them). Memory is what render reports "
      "(triangle_bytes + svo_bytes); `lowpoly` has the memory of `lod` (or of `svo_vmf` where "
      "the LOD kept the full triangles). `lod (svo)` and `lod (lowpoly)` say what the hybrid "
      "selection rendered the asset as.\n\n";
  md += "## Who wins at equal memory\n\n" + VerdictTable(rows) + "\n";
  md +=
      "error ratio: svolod's LOD error over the low-poly's (below 1: svolod is more accurate); "
      "render time ratio: svolod's over the low-poly's.\n\n";
  md += "## Charts\n\n" + Charts(dir, rows) + "\n";
  md += Table1(tables.table1, tables.table1_asset);
  md += Table2(tables.table2, tables.table2_setup);
  md += Figure5(tables.figure5, tables.figure5_setup);
  md += Stability(tables.stability, tables.figure4);
  if (!tables.stability.empty())
    format::WriteFileAtomically(dir / "stability.csv", StabilityCsv(tables.stability));
  md += "## All rows\n\nSee results.csv.\n";
  format::WriteFileAtomically(dir / "report.md", md);
}

}  // namespace svolod::tools
