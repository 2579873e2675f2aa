#include "bench_report.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "svolod/format/atomic_file.h"

namespace svolod::tools {
namespace {

void WriteText(const std::filesystem::path& path, const std::string& text) {
  format::WriteFileAtomically(path, {reinterpret_cast<const std::byte*>(text.data()), text.size()});
}

std::string Format(const char* format, auto... values) {
  char text[512];
  std::snprintf(text, sizeof text, format, values...);
  return text;
}

std::string Csv(const std::deque<BenchRow>& rows) {
  std::string out =
      "asset,size_px,method,memory_bytes,lod_error,lod_error_object,rmse,noise_floor,render_s,"
      "bake_s,triangle_bytes,svo_bytes,rmse_object,noise_floor_object,object_pixels,vres\n";
  for (const BenchRow& r : rows)
    out += Format("%s,%d,%s,%llu,%.6f,%.6f,%.6f,%.6f,%.4f,%.3f,%llu,%llu,%.6f,%.6f,%zu,%u\n",
                  r.asset.c_str(), r.size_px, r.method.c_str(),
                  static_cast<unsigned long long>(r.memory_bytes), r.lod_error, r.lod_error_object,
                  r.rmse, r.noise_floor, r.render_s, r.bake_s,
                  static_cast<unsigned long long>(r.triangle_bytes),
                  static_cast<unsigned long long>(r.svo_bytes), r.rmse_object, r.noise_floor_object,
                  r.object_pixels, r.vres);
  return out;
}

const BenchRow* Find(const std::deque<BenchRow>& rows, const std::string& asset, int size,
                     const std::string& method) {
  for (const BenchRow& r : rows)
    if (r.asset == asset && r.size_px == size && r.method == method) return &r;
  return nullptr;
}

// Per asset and size: svolod's LOD (or, where it kept triangles, the SVO at Eq. 1-2's vres)
// against the low-poly of the same memory, on the asset's own pixels.
std::string VerdictTable(const std::deque<BenchRow>& rows) {
  std::string out =
      "| asset | px | svolod | memory KiB | LOD error (object) | low-poly LOD error | error ratio "
      "| render time ratio | wins |\n| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | --- "
      "|\n";
  std::vector<std::pair<std::string, int>> keys;
  for (const BenchRow& r : rows)
    if (std::find(keys.begin(), keys.end(), std::pair(r.asset, r.size_px)) == keys.end())
      keys.emplace_back(r.asset, r.size_px);
  for (const auto& [asset, size] : keys) {
    const BenchRow* lod = Find(rows, asset, size, "lod");
    const BenchRow* svo = lod && lod->svo_bytes > 0 ? lod : Find(rows, asset, size, "svo_vmf");
    const BenchRow* low = Find(rows, asset, size, "lowpoly");
    if (!svo || !low) continue;
    const double error_ratio = svo->lod_error_object / std::max(low->lod_error_object, 1e-6);
    const double time_ratio = svo->render_s / std::max(low->render_s, 1e-6);
    const char* wins = error_ratio < 1 && time_ratio <= 1 ? "svolod"
                       : error_ratio < 1                  ? "svolod on error, low-poly on time"
                       : time_ratio <= 1                  ? "low-poly on error, svolod on time"
                                                          : "low-poly";
    out += Format("| %s | %d | %s | %.1f | %.4f | %.4f | %.2fx | %.2fx | %s |\n", asset.c_str(),
                  size, svo->method.c_str(), static_cast<double>(svo->memory_bytes) / 1024,
                  svo->lod_error_object, low->lod_error_object, error_ratio, time_ratio, wins);
  }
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
      WriteText(file, text);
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
    WriteText(dir / "charts" / "bakes.csv", bakes);
    script +=
        "set logscale y\nset title 'bake time against vres'\nset xlabel 'vres'\n"
        "set ylabel 'bake s'\nset output '" +
        (dir / "charts" / "bake_vs_vres.png").string() + "'\nplot '" +
        (dir / "charts" / "bakes.csv").string() + "' using 1:2 with points title 'bakes'\n";
    markdown += "![bake time against vres](charts/bake_vs_vres.png)\n";
  }
  WriteText(dir / "charts" / "charts.gp", script);
  if (std::system(
          ("gnuplot '" + (dir / "charts" / "charts.gp").string() + "' 2>/dev/null").c_str()) != 0)
    return "(gnuplot failed on charts/charts.gp)\n";
  return markdown;
}

}  // namespace

void WriteBenchReport(const std::filesystem::path& dir, const std::deque<BenchRow>& rows, int spp) {
  WriteText(dir / "results.csv", Csv(rows));
  std::string md = "# svolod bench\n\n";
  md += Format("Each asset framed to N px (in a 2N x 2N image), %d spp, lit by a sky and a sun. ",
               spp);
  md +=
      "Errors are sRGB RMSE against the full mesh rendered with other random numbers, with the "
      "noise floor (the full mesh against itself) taken out in quadrature, over the asset's own "
      "pixels (and whatever a method adds around them). Memory is what render reports "
      "(triangle_bytes + svo_bytes); `lowpoly` has the memory of `lod` (or of `svo_vmf` where "
      "the LOD kept triangles).\n\n";
  md += "## Who wins at equal memory\n\n" + VerdictTable(rows) + "\n";
  md +=
      "error ratio: svolod's LOD error over the low-poly's (below 1: svolod is more accurate); "
      "render time ratio: svolod's over the low-poly's.\n\n";
  md += "## Charts\n\n" + Charts(dir, rows) + "\n";
  md += "## All rows\n\nSee results.csv.\n";
  WriteText(dir / "report.md", md);
}

}  // namespace svolod::tools
