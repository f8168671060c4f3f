// `facet compare A.exr B.exr -o heat.png`: relative-error heatmap and statistics of a render B
// (compressed material) against a reference render A (measured material); see
// renderer/compare/image_compare.h for the definitions (floor, mask, PSNR peak). A and B must
// have R, G and B; no output may be an input, and a failure leaves every existing file as it
// was (renderer/image/output_files.h).
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "brdf/util/error.h"
#include "renderer/compare/compare_report.h"
#include "renderer/compare/gnuplot.h"
#include "renderer/compare/heatmap.h"
#include "renderer/compare/image_compare.h"
#include "renderer/image/image.h"
#include "renderer/image/output_files.h"

namespace facet::app {

namespace {
struct CompareArgs {
  std::string reference, compressed, heatmap, mask, cosines, json, side_by_side;
  double floor = 0.05, abs_floor = 0.0, max_error = 0.0, decades = 2.0;
  bool log = false, psnr_one = false;
  float exposure = 0.f;
};
// CLI11's PositiveNumber prints DBL_MAX in its message; this one says what is expected.
const CLI::Validator kPositive(
    [](std::string& v) {
      try {
        double d = std::stod(v);
        if (d > 0.0 && std::isfinite(d)) return std::string();
      } catch (...) {
      }
      return "expected a positive number, got '" + v + "'";
    },
    "POSITIVE");
}  // namespace

void add_compare_command(CLI::App& app) {
  static CompareArgs a;
  auto* cmd = app.add_subcommand(
      "compare", "relative-error heatmap and statistics of B (compressed) against A (reference)");
  cmd->add_option("reference", a.reference, "A: the reference image (EXR)")->required()->check(CLI::ExistingFile);
  cmd->add_option("compressed", a.compressed, "B: the image to compare (EXR)")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", a.heatmap, "heatmap PNG with a colour bar");
  cmd->add_option("--mask", a.mask, "object pixels: alpha (or luminance) >= 0.5; default: A's alpha, else all")
      ->check(CLI::ExistingFile);
  cmd->add_option("--cosines", a.cosines,
                  "image with the view cosine in R and the light cosine in G at each pixel's first "
                  "hit (0 in G: no light sample): adds statistics near grazing (|cos| < cos 80°) vs the rest")
      ->check(CLI::ExistingFile);
  cmd->add_option("--floor", a.floor, "dark-pixel floor as a fraction of the mean object luminance")
      ->capture_default_str()
      ->check(kPositive);
  cmd->add_option("--abs-floor", a.abs_floor, "absolute luminance floor (overrides --floor)")
      ->check(kPositive);
  cmd->add_option("--max-error", a.max_error,
                  "top of the colour scale as a fraction (0.2 = 20 %); default: the 99th percentile rounded up")
      ->check(kPositive);
  cmd->add_flag("--log", a.log, "logarithmic colour scale");
  cmd->add_option("--decades", a.decades, "decades shown by the logarithmic scale")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 12.0));
  cmd->add_flag("--psnr-peak-one", a.psnr_one, "PSNR with peak 1 instead of the largest reference luminance");
  cmd->add_option("--json", a.json, "write the statistics as JSON");
  cmd->add_option("--side-by-side", a.side_by_side, "figure PNG: A | B | heatmap");
  cmd->add_option("--exposure", a.exposure, "exposure (stops) for A and B in the side-by-side figure")->capture_default_str();
  cmd->callback([] {
    using namespace render;
    // Every output is checked before anything is read or written: not a folder, its folder
    // there and writable, not one of the inputs, not named twice. All of them are written to
    // temporaries and moved into place together at the end.
    OutputFiles out;
    out.add_input(a.reference, "A");
    out.add_input(a.compressed, "B");
    if (!a.mask.empty()) out.add_input(a.mask, "--mask");
    if (!a.cosines.empty()) out.add_input(a.cosines, "--cosines");
    std::string heatmap_tmp = a.heatmap.empty() ? "" : out.add(a.heatmap, "-o");
    std::string side_tmp = a.side_by_side.empty() ? "" : out.add(a.side_by_side, "--side-by-side");
    std::string json_tmp = a.json.empty() ? "" : out.add(a.json, "--json");

    Image ref = read_image(a.reference, nullptr, 3);
    Image cmp = read_image(a.compressed, nullptr, 3);
    CompareOptions opt;
    opt.floor_fraction = a.floor;
    opt.floor_absolute = a.abs_floor;
    opt.psnr_peak = a.psnr_one ? PsnrPeak::one : PsnrPeak::max_reference;
    opt.reference_name = a.reference;
    opt.compressed_name = a.compressed;
    PixelMasks masks;
    if (!a.mask.empty()) {
      masks.object = mask_from_image(read_image(a.mask), a.mask);
      masks.object_name = a.mask;
    }
    if (!a.cosines.empty()) {
      masks.grazing = grazing_from_cosine_image(read_image(a.cosines, nullptr, 2), a.cosines);
      masks.grazing_name = a.cosines;
    }
    CompareResult r = compare_images(ref, cmp, opt, masks);
    HeatmapScale scale = a.max_error > 0.0
                             ? (a.log ? log_scale(a.max_error, a.decades) : linear_scale(a.max_error))
                             : auto_scale(r.all.p99, a.log, a.decades);
    if (!heatmap_tmp.empty()) write_heatmap_png(heatmap_tmp, r, scale);
    if (!side_tmp.empty()) write_side_by_side_png(side_tmp, ref, cmp, r, scale, a.exposure);
    if (!json_tmp.empty()) {
      nlohmann::json j = r;
      j["heatmap_scale"] = {{"log", scale.log}, {"lo", scale.lo}, {"hi", scale.hi}, {"rule", scale.rule}};
      write_text_file_atomic(json_tmp, j.dump(2) + "\n");
    }
    out.commit();
    std::cout << markdown_table(r) << "\n" << describe_method(r);
    if (!a.heatmap.empty()) std::cout << "heatmap: " << a.heatmap << " (" << scale.rule << ")\n";
    if (!a.side_by_side.empty()) std::cout << "side by side: " << a.side_by_side << "\n";
    if (!a.json.empty()) std::cout << "statistics: " << a.json << "\n";
  });
}

}  // namespace facet::app
