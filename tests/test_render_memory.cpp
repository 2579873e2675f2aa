// A render's memory, predicted before anything is tessellated or baked (scene/resource_estimate.h):
// the prediction bounds the measured peak on the example city, a render that would not fit is
// refused at once with exit 2 and the lambda that fits, and that lambda does fit.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "support/cli.h"
#include "support/file_bytes.h"

namespace svolod {
namespace {

using nlohmann::json;
using test_support::CliResult;
using test_support::Quote;
using test_support::TempDir;

class RenderMemory : public testing::Test {
 protected:
  void SetUp() override {
    const CliResult city =
        Run("example-city " + Quote(dir_.path() / "city") + " --blocks-x 1 --blocks-z 2");
    ASSERT_EQ(city.exit_code, 0) << city.err;
    scene_ = dir_.path() / "city" / "city.json";
  }
  CliResult Run(const std::string& args) { return test_support::RunCli(SVOLOD_BIN, args, dir_); }
  // Renders at `lambda` (a small image, 1 spp) and returns the stats JSON.
  json Render(const std::string& lambda, const std::string& extra = "") {
    const auto stats = dir_.path() / ("stats_" + lambda + ".json");
    const CliResult r =
        Run("render " + Quote(scene_) + " -o " + Quote(dir_.path() / ("l" + lambda + ".exr")) +
            " --width 320 --height 180 --spp 1 --lambda " + lambda + " --cache " +
            Quote(dir_.path() / "cache") + " --stats-json " + Quote(stats) + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::ifstream in(stats);
    return json::parse(in);
  }

  TempDir dir_;
  std::filesystem::path scene_;
};

TEST_F(RenderMemory, ThePredictionBoundsThePeakAndTheFirstPixelIsTimed) {
  for (const std::string lambda : {"0", "1"}) {
    const json s = Render(lambda);
    const auto peak = s["memory"]["peak_rss_bytes"].get<double>();
    const json& p = s["memory"]["predicted"];
    const auto resident = p["resident_bytes"].get<double>();
    EXPECT_GE(resident, peak) << "lambda " << lambda << ": " << p;
    EXPECT_LE(resident, 2.5 * peak) << "lambda " << lambda << ": " << p;
    EXPECT_GT(p["triangles"].get<double>(), 0);
    if (lambda == "1") {
      EXPECT_GT(p["bakes"].get<int>(), 0);  // a cold cache
      EXPECT_GT(p["svo_bytes"].get<double>(), 0);
    }
    const json& t = s["time"];
    EXPECT_GE(t["first_pixel_s"].get<double>(), t["bake_s"].get<double>());
    EXPECT_LE(t["first_pixel_s"].get<double>(), t["total_s"].get<double>());
  }
  // Warm, the files' own sizes stand for the SVOs (those of groups kept as triangles too) and no
  // bake is predicted.
  const json warm = Render("1");
  EXPECT_EQ(warm["memory"]["predicted"]["bakes"], 0);
  EXPECT_EQ(warm["memory"]["predicted"]["bake_bytes"], 0);
  EXPECT_GE(warm["memory"]["predicted"]["svo_bytes"], warm["memory"]["svo_bytes"]);
}

TEST_F(RenderMemory, WhatDoesNotFitIsRefusedWithTheLambdaThatFits) {
  const json full = Render("0");
  const auto resident = full["memory"]["predicted"]["resident_bytes"].get<std::uint64_t>();
  const std::string budget = std::to_string(resident * 3 / 4);
  const CliResult refused =
      Run("render " + Quote(scene_) + " -o " + Quote(dir_.path() / "refused.exr") +
          " --width 320 --height 180 --spp 1 --lambda 0 --memory-budget " + budget);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("city.json: at lambda 0 this render needs about"), std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("--memory-budget allows"), std::string::npos) << refused.err;
  EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;
  EXPECT_FALSE(std::filesystem::exists(dir_.path() / "refused.exr"));
  std::smatch m;
  const std::regex fits("--lambda ([0-9.e+-]+) fits");
  ASSERT_TRUE(std::regex_search(refused.err, m, fits)) << refused.err;
  const std::string lambda = m[1];
  EXPECT_GT(std::stod(lambda), 0);
  // The lambda it names renders under the same budget.
  const json s = Render(lambda, " --memory-budget " + budget);
  EXPECT_LE(s["memory"]["predicted"]["resident_bytes"].get<std::uint64_t>(), std::stoull(budget));

  // A budget below what any lambda needs says so; a budget that is not a size is refused.
  const CliResult none = Run("render " + Quote(scene_) + " -o " + Quote(dir_.path() / "n.exr") +
                             " --width 320 --height 180 --memory-budget 1M");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("no lambda fits"), std::string::npos) << none.err;
  const CliResult bad = Run("render " + Quote(scene_) + " -o " + Quote(dir_.path() / "b.exr") +
                            " --memory-budget lots");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--memory-budget must be"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace svolod
