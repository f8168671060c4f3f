// `facet compare A.exr B.exr -o heat.png`: relative-error heatmap and statistics of a render B
// (compressed material) against a reference render A (measured material); see
// analysis/compare/image_compare.h for the definitions (floor, mask, PSNR peak). When A and B
// are independent facet renders (variance layers; another seed or disjoint sample ranges),
// also the compression error apart from the noise (analysis/compare/bias_estimate.h). A and B must
// have R, G and B; no output may be an input, and a failure leaves every existing file as it
// was (renderer/image/output_files.h).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "brdf/util/error.h"
#include "analysis/compare/compare_report.h"
#include "analysis/compare/gnuplot.h"
#include "analysis/compare/heatmap.h"
#include "analysis/compare/image_compare.h"
#include "renderer/image/image.h"
#include "renderer/image/output_files.h"
#include "renderer/image/render_files.h"

namespace facet::app {

namespace {
struct CompareArgs {
  std::string reference, compressed, heatmap, mask, cosines, json, side_by_side, bias_map;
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

// A render EXR as facet render / facet merge write it (variance layer, facet:spp), or nothing.
std::optional<render::RenderFile> render_file_of(const std::string& path) {
  render::finish_render_write(path);  // a render pair whose write was killed after its commit point
  render::ImageHeader h = render::read_image_header(path);
  auto has = [&](const char* c) { return std::find(h.channels.begin(), h.channels.end(), c) != h.channels.end(); };
  if (!has("variance.R") || !has("variance.G") || !has("variance.B") || !h.meta.count("facet:spp")) return std::nullopt;
  return render::read_render_file(path);
}

int64_t spp_of(const render::RenderFile& f) {
  const std::string& t = f.meta.at("facet:spp");
  char* end = nullptr;
  long long n = std::strtoll(t.c_str(), &end, 10);
  if (t.empty() || end != t.c_str() + t.size() || n < 1) fail(f.path, ": metadata facet:spp is '", t, "', expected a sample count ≥ 1");
  return n;
}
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
  cmd->add_option("--bias-map", a.bias_map,
                  "figure PNG: the compression error with the noise removed | the noise floor (A and B "
                  "must be independent facet renders: another seed or disjoint sample ranges)");
  cmd->add_option("--exposure", a.exposure, "exposure (stops) for A and B in the side-by-side figure")->capture_default_str();
  cmd->callback([] {
    render::require_image_io();  // a missing image module fails now, not after the work
    using namespace render;
    using namespace analysis;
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
    std::string bias_tmp = a.bias_map.empty() ? "" : out.add(a.bias_map, "--bias-map");

    // A render EXR is read once, with its variance layers; any other image as an image.
    std::optional<RenderFile> fa = render_file_of(a.reference), fb = render_file_of(a.compressed);
    Image ref = fa ? fa->mean : read_image(a.reference, nullptr, 3);
    Image cmp = fb ? fb->mean : read_image(a.compressed, nullptr, 3);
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
    // The compression error apart from noise, when both are independent renders with variances.
    std::optional<BiasResult> bias;
    std::string no_bias;
    {
      std::string why;
      if (!fa || !fb)
        no_bias = str(!fa ? a.reference : a.compressed,
                      " is not a facet render with a variance layer, so the noise cannot be taken apart from the error");
      else if (!independent_renders(fa->meta, fb->meta, &why))
        no_bias = why;
      else if (spp_of(*fa) < 2 || spp_of(*fb) < 2)
        no_bias = str(spp_of(*fa) < 2 ? a.reference : a.compressed,
                      " has 1 sample per pixel: without a sample variance the noise is unknown");
      else
        bias = estimate_bias(noisy_luminance({a.reference, &fa->mean, &fa->variance, &fa->luminance_variance, spp_of(*fa)}),
                             noisy_luminance({a.compressed, &fb->mean, &fb->variance, &fb->luminance_variance, spp_of(*fb)}),
                             r.mask, r.grazing, r.floor);
    }
    if (!bias_tmp.empty()) {
      if (!bias) fail("--bias-map: ", no_bias);
      HeatmapScale bscale = a.max_error > 0.0 ? (a.log ? log_scale(a.max_error, a.decades) : linear_scale(a.max_error))
                                              : auto_scale(bias_maps_p99(*bias), a.log, a.decades);
      write_bias_maps_png(bias_tmp, *bias, bscale);
    }
    if (!json_tmp.empty()) {
      nlohmann::json j = r;
      if (bias) j["compression_error"] = *bias;
      else j["compression_error_unavailable"] = no_bias;
      j["heatmap_scale"] = {{"log", scale.log}, {"lo", scale.lo}, {"hi", scale.hi}, {"rule", scale.rule}};
      write_text_file_atomic(json_tmp, j.dump(2) + "\n");
    }
    out.commit();
    std::cout << "Relative error, noise included:\n\n" << markdown_table(r) << "\n" << describe_method(r);
    if (bias)
      std::cout << "\nCompression error apart from noise:\n\n" << bias_markdown_table(*bias) << "\n" << describe_bias_method(*bias);
    else
      std::cout << "\n(no compression error apart from noise: " << no_bias << ")\n";
    if (!a.heatmap.empty()) std::cout << "heatmap: " << a.heatmap << " (" << scale.rule << ")\n";
    if (!a.side_by_side.empty()) std::cout << "side by side: " << a.side_by_side << "\n";
    if (!a.json.empty()) std::cout << "statistics: " << a.json << "\n";
    if (!a.bias_map.empty()) std::cout << "compression error and noise floor: " << a.bias_map << "\n";
  });
}

}  // namespace facet::app
