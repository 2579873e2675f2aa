// svolod inspect FILE [--json] [--verify]: explains an .svo file (header, sections, bytes per voxel
// laid out like the paper's Table 1, levels, metadata) and optionally verifies all of it.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "exit_codes.h"
#include "svo_report.h"
#include "svolod/format/error.h"
#include "svolod/format/reader.h"

namespace svolod::tools {

namespace {

using format::SectionKind;
using format::SvoFile;
using nlohmann::json;

std::string Num(const json& j) {
  return j.dump();
}

void PrintText(const json& r) {
  std::printf("file          %s\n", r["file"].get<std::string>().c_str());
  std::printf("format        %s (contours: %s, inner attributes: %s, coverage: %s)\n",
              r["format_version"].get<std::string>().c_str(),
              r["flags"]["contours"].get<bool>() ? "yes" : "no",
              r["flags"]["inner_attributes"].get<bool>() ? "yes" : "no",
              r["flags"]["coverage"].get<bool>() ? "yes" : "no");
  std::printf("bounds        %s .. %s\n", Num(r["bbox"]["min"]).c_str(),
              Num(r["bbox"]["max"]).c_str());
  std::printf("root cube     %s, size %s\n", Num(r["root"]["min"]).c_str(),
              Num(r["root"]["size"]).c_str());
  std::printf("octree        vres %s, depth %s, distribution %s\n", Num(r["vres"]).c_str(),
              Num(r["depth"]).c_str(), r["distribution"].get<std::string>().c_str());
  std::printf("counts        %s voxels, %s inner nodes, %s BRDF entries\n",
              Num(r["voxels"]).c_str(), Num(r["inner_nodes"]).c_str(),
              Num(r["brdf_entries"]).c_str());

  std::printf("\nsections\n  %-16s %12s %12s  %s\n", "kind", "offset", "size", "checksum");
  for (const json& s : r["sections"])
    std::printf("  %-16s %12s %12s  %016llx\n", s["kind"].get<std::string>().c_str(),
                Num(s["offset"]).c_str(), Num(s["size"]).c_str(),
                static_cast<unsigned long long>(s["checksum"].get<std::uint64_t>()));

  std::printf("\nbytes by component (the paper's Table 1)\n  %-20s %12s %12s\n", "component",
              "bytes", "per voxel");
  const json& bytes = r["bytes"];
  const json& per = r["bytes_per_voxel"];
  const std::string normals = "normals (" + r["distribution"].get<std::string>() + ")";
  const std::pair<const char*, std::string> rows[] = {{"nodes", "inner nodes"},
                                                      {"geometry", "geometry"},
                                                      {"normals", normals},
                                                      {"brdf", "BRDF table"},
                                                      {"inner_attributes", "inner attributes"},
                                                      {"coverage", "coverage"}};
  for (const auto& [key, label] : rows)
    std::printf("  %-20s %12s %12.3f\n", label.c_str(), Num(bytes[key]).c_str(),
                per[key].get<double>());
  std::printf("  %-20s %12s\n", "header and table", Num(bytes["header"]).c_str());
  std::printf("  %-20s %12s\n", "metadata", Num(bytes["metadata"]).c_str());
  std::printf("  %-20s %12s\n", "alignment padding", Num(bytes["padding"]).c_str());
  std::printf("  %-20s %12s %12.3f\n", "total", Num(bytes["total"]).c_str(),
              per["total"].get<double>());

  std::printf("\nlevels\n  %5s %14s %14s\n", "level", "nodes", "voxels");
  for (const json& l : r["levels"])
    std::printf("  %5s %14s %14s\n", Num(l["level"]).c_str(), Num(l["nodes"]).c_str(),
                Num(l["voxels"]).c_str());

  std::printf("\nmetadata\n%s\n", r["metadata"].dump(2).c_str());
  std::printf("\n%s\n", r["verified"].get<bool>()
                            ? "verified: every checksum, link and record is valid"
                            : "not verified: checked header and section table only (--verify "
                              "checks everything)");
}

}  // namespace

Command RegisterInspect(CLI::App& app) {
  struct Options {
    std::string path;
    bool json = false;
    bool verify = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("inspect", "Explain (and verify) an .svo file");
  sub->add_option("file", options->path, "the .svo file")->required();
  sub->add_flag("--json", options->json, "print one JSON object instead of text");
  sub->add_flag("--verify", options->verify,
                "check every checksum, link and record; exit 0 only when the file is intact");
  return {sub, [options]() -> int {
            try {
              const SvoFile file = SvoFile::Open(options->path);
              if (options->verify) file.Verify();
              const json report = SvoReport(file, options->verify);
              if (options->json)
                std::printf("%s\n", report.dump(2).c_str());
              else
                PrintText(report);
              return kExitOk;
            } catch (const format::FormatError& e) {
              PrintError(e.what());
            } catch (const format::IoError& e) {
              PrintError(e.what());
            }
            return kExitBadInput;
          }};
}

}  // namespace svolod::tools
