// svolod compare TEST REFERENCE [--diff DIFF.png] [--json]: the image error an LOD costs. RMSE
// on display values (sRGB-encoded, clamped to [0, 1]), the measure the paper's Table 2 reports,
// plus linear RMSE, PSNR and the largest difference; --diff writes |TEST - REFERENCE| scaled so
// the paper's RMSE target (0.03) shows as mid grey.
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "exit_codes.h"
#include "image_io.h"
#include "output_paths.h"
#include "svolod/format/error.h"
#include "svolod/runtime/image_error.h"

namespace svolod::tools {

namespace {

// OpenImageIO's perceptual comparison (Yee 2004: visible differences under a model of luminance
// and spatial sensitivity): the fraction of pixels a viewer would see differ.
double PerceptualFailFraction(const runtime::Image& test, const runtime::Image& reference) {
  const OIIO::ImageSpec spec(test.width, test.height, 3, OIIO::TypeDesc::FLOAT);
  const OIIO::ImageBuf a(spec, const_cast<float*>(test.rgb.data()));
  const OIIO::ImageBuf b(spec, const_cast<float*>(reference.rgb.data()));
  OIIO::ImageBufAlgo::CompareResults result;
  const int failed = OIIO::ImageBufAlgo::compare_Yee(a, b, result);
  return static_cast<double>(failed) / static_cast<double>(std::max(1, test.width * test.height));
}

}  // namespace

Command RegisterCompare(CLI::App& app) {
  struct Options {
    std::string test, reference, diff;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("compare", "Image error of a render against a reference");
  sub->add_option("test", o->test, "the image to judge (EXR, PNG, ...)")->required();
  sub->add_option("reference", o->reference, "the ground truth, e.g. a --lambda 0 render")
      ->required();
  sub->add_option("--diff", o->diff, "write a difference image (|test - reference|)");
  sub->add_flag("--json", o->json, "print one JSON object");
  return {sub, [o]() -> int {
            if (!o->diff.empty()) {
              std::string problem = OutputProblem(o->diff, {o->test, o->reference});
              if (problem.empty() && !HasImageWriter(o->diff))
                problem = o->diff + ": no image writer for this extension";
              if (!problem.empty()) {
                PrintError(problem.c_str());
                return kExitBadInput;
              }
            }
            runtime::Image test, reference;
            try {
              test = ReadLinearImage(o->test);
              reference = ReadLinearImage(o->reference);
            } catch (const format::IoError& e) {
              PrintError(e.what());
              return kExitBadInput;
            }
            if (test.width != reference.width || test.height != reference.height) {
              const std::string message = o->test + ": " + std::to_string(test.width) + "x" +
                                          std::to_string(test.height) + " does not match " +
                                          o->reference + ": " + std::to_string(reference.width) +
                                          "x" + std::to_string(reference.height);
              PrintError(message.c_str());
              return kExitBadInput;
            }
            for (const auto* image : {&test, &reference})
              if (!std::all_of(image->rgb.begin(), image->rgb.end(),
                               [](float v) { return std::isfinite(v); })) {
                const std::string message =
                    (image == &test ? o->test : o->reference) +
                    ": holds NaN or infinite pixels (a render gone wrong), no error to report";
                PrintError(message.c_str());
                return kExitBadInput;
              }
            const runtime::ImageError e = runtime::CompareImages(test, reference);
            if (std::isnan(e.rmse_srgb)) {  // no error to report: a render gone wrong
              const std::string message =
                  o->test + " or " + o->reference + ": pixel values are NaN, no RMSE";
              PrintError(message.c_str());
              return kExitBadInput;
            }
            if (!o->diff.empty()) {
              runtime::Image diff = test;
              for (std::size_t i = 0; i < diff.rgb.size(); ++i) {
                const float d = std::abs(runtime::LinearToSrgb(test.rgb[i]) -
                                         runtime::LinearToSrgb(reference.rgb[i]));
                // 0.03 (the RMSE target) maps to display value 0.5, then back to linear.
                const float v = std::min(1.0f, d / 0.06f);
                diff.rgb[i] = v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
              }
              try {
                WriteSrgbImage(o->diff, diff);
              } catch (const format::IoError& err) {
                PrintError(err.what());
                return kExitIoError;
              }
            }
            const nlohmann::json j = {
                {"test", o->test},
                {"reference", o->reference},
                {"rmse", e.rmse_srgb},
                {"rmse_linear", e.rmse_linear},
                {"rel_mse", e.rel_mse},
                {"perceptual_fail_fraction", PerceptualFailFraction(test, reference)},
                {"psnr_db", std::isinf(e.psnr_db) ? 999.0 : e.psnr_db},
                {"max_abs", e.max_abs_srgb}};
            if (o->json)
              std::printf("%s\n", j.dump().c_str());
            else
              std::printf("%s vs %s: RMSE %.4f (sRGB), %.4f (linear), PSNR %.1f dB, max %.3f\n",
                          o->test.c_str(), o->reference.c_str(), e.rmse_srgb, e.rmse_linear,
                          e.psnr_db, e.max_abs_srgb);
            return kExitOk;
          }};
}

}  // namespace svolod::tools
