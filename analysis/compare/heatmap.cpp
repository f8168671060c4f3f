// Heatmap images and their gnuplot figures (see heatmap.h). The figure is one gnuplot plot in
// image-pixel coordinates: each panel is an 8-bit RGB file drawn `with rgbimage` at its own
// origin, so the colours in the PNG are exactly those computed here; the colour bar comes from
// a palette defined from the same viridis knots and a dummy palette plot (NaN, draws nothing).
#include "analysis/compare/heatmap.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "brdf/util/error.h"
#include "analysis/compare/gnuplot.h"

namespace facet::analysis {

using namespace facet::render;  // the layer below: images, renders, scenes

namespace {

// Figure geometry in PNG pixels.
constexpr int kMarginLeft = 20, kPanelGap = 24, kColorbarGap = 18, kColorbarW = 22;
constexpr int kColorbarLabels = 110, kTop1 = 64, kTop3 = 84, kBottom = 76, kMinWidth = 720;

unsigned char to_byte(float v) {
  if (!std::isfinite(v)) v = 0.f;
  return static_cast<unsigned char>(std::lround(std::clamp(v, 0.f, 1.f) * 255.f));
}

std::vector<unsigned char> image_bytes(const Image& display) {
  std::vector<unsigned char> b(display.pixel_count() * 3);
  for (size_t i = 0; i < display.pixel_count(); ++i)
    for (int c = 0; c < 3; ++c) b[i * 3 + c] = to_byte(display.pixels[i * display.channels + c]);
  return b;
}

std::vector<unsigned char> tone_mapped_bytes(const Image& linear, float exposure) {
  float k = std::exp2(exposure);
  std::vector<unsigned char> b(linear.pixel_count() * 3);
  for (size_t i = 0; i < linear.pixel_count(); ++i)
    for (int c = 0; c < 3; ++c) b[i * 3 + c] = to_byte(srgb_encode(linear.pixels[i * linear.channels + c] * k));
  return b;
}

std::string pct(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g %%", v * 100.0);
  return buf;
}

std::string base_name(const std::string& p) { return std::filesystem::path(p).filename().string(); }

std::string default_title(const CompareResult&) {
  return "relative error |B - A| / max(A, floor) of luminance";
}

std::string caption(const CompareResult& r, const HeatmapScale& s) {
  std::ostringstream os;
  os << "A = " << base_name(r.reference_name) << " (reference),  B = " << base_name(r.compressed_name)
     << ",  luminance floor " << std::setprecision(3) << r.floor << "\n"
     << r.all.count << " object pixels:  mean " << pct(r.all.mean) << ",  median " << pct(r.all.median)
     << ",  p95 " << pct(r.all.p95) << ",  p99 " << pct(r.all.p99) << "\n"
     << "colour " << s.rule << ", clamped at the top"
     << (r.all.count < r.mask.size() ? ";  grey: background (not an object pixel)" : "");
  return os.str();
}

// The gnuplot script for a figure whose panels are files panel0.rgb... in the script's folder.
std::string figure_script(const FigureLayout& L, int w, int h, const HeatmapScale& scale,
                          const std::string& title, const std::vector<std::string>& panel_titles,
                          const std::string& caption_text) {
  auto sx = [&](double px) { return px / L.width; };
  auto sy = [&](double py) { return 1.0 - py / L.height; };  // from the top, in screen units
  double gap_units = kPanelGap / L.scale;
  double x_max = L.panels * w + (L.panels - 1) * gap_units - 0.5;
  std::ostringstream g;
  g.precision(10);
  g << "# facet: relative-error figure; panels are 8-bit RGB files, top row first\n"
    << "if (!exists(\"outfile\")) outfile = 'figure.png'\n"
    << "set terminal pngcairo size " << L.width << "," << L.height
    << " noenhanced font 'Sans,10' background rgb 'white'\n"
    << "set output outfile\n"
    << "unset key; unset xtics; unset ytics; unset border\n"
    << "set lmargin at screen " << sx(L.panel_x[0]) << "\n"
    << "set rmargin at screen " << sx(L.panel_x[L.panels - 1] + L.panel_w) << "\n"
    << "set tmargin at screen " << sy(L.panel_y) << "\n"
    << "set bmargin at screen " << sy(L.panel_y + L.panel_h) << "\n"
    << "set xrange [-0.5:" << x_max << "]\n"
    << "set yrange [-0.5:" << h - 0.5 << "]\n";
  g << "set palette defined (";
  const auto& knots = viridis_knots();
  for (size_t i = 0; i < knots.size(); ++i)
    g << (i ? ", " : "") << knots[i].first << " " << knots[i].second[0] << " "
      << knots[i].second[1] << " " << knots[i].second[2];
  g << ")\n";
  if (scale.log) g << "set logscale cb\n";
  g << "set cbrange [" << scale.lo * 100.0 << ":" << scale.hi * 100.0 << "]\n"
    << "set cbtics (";
  std::vector<double> ticks = scale.ticks();
  for (size_t i = 0; i < ticks.size(); ++i) g << (i ? ", " : "") << ticks[i] * 100.0;
  g << ")\n"
    << "set format cb '%g'\n"
    << "set cblabel 'relative error [%]' offset 1,0\n"
    << "set colorbox user origin screen " << sx(L.colorbar_x) << ", screen "
    << sy(L.panel_y + L.panel_h) << " size screen " << sx(L.colorbar_w) << ", screen "
    << double(L.panel_h) / L.height << "\n";
  g << "set label 1 " << gnuplot_text(title) << " at screen 0.5, screen " << sy(22)
    << " center font 'Sans,12'\n";
  for (size_t k = 0; k < panel_titles.size(); ++k)
    g << "set label " << 2 + k << " " << gnuplot_text(panel_titles[k]) << " at screen "
      << sx(L.panel_x[k] + L.panel_w / 2.0) << ", screen " << sy(L.panel_y - 10)
      << " center font 'Sans,11'\n";
  g << "set label 9 " << gnuplot_text(caption_text) << " at screen " << sx(kMarginLeft)
    << ", screen " << sy(L.panel_y + L.panel_h + 20) << " left\n";
  g << "plot ";
  for (int k = 0; k < L.panels; ++k)
    g << "'panel" << k << ".rgb' binary array=(" << w << "," << h
      << ") flipy format='%uchar' origin=(" << k * (w + gap_units) << ",0) with rgbimage, ";
  g << "NaN with points lc palette\n";
  return g.str();
}

void write_figure(const std::string& png_path, const FigureLayout& L, int w, int h,
                  const std::vector<std::vector<unsigned char>>& panels,
                  const HeatmapScale& scale, const std::string& title,
                  const std::vector<std::string>& panel_titles, const std::string& caption_text) {
  ScratchDir dir("facet-figure");
  for (size_t k = 0; k < panels.size(); ++k)
    write_file_atomic(dir.path() + "/panel" + std::to_string(k) + ".rgb", panels[k].data(), panels[k].size());
  std::string script = dir.path() + "/figure.gp";
  write_text_file_atomic(script, figure_script(L, w, h, scale, title, panel_titles, caption_text));
  run_gnuplot_to_png(script, png_path, "cd " + gnuplot_path(dir.path()));
}

void check_result(const CompareResult& r) {
  if (r.width <= 0 || r.height <= 0 || r.relative_error.size() != size_t(r.width) * r.height ||
      r.mask.size() != r.relative_error.size())
    fail("heatmap: the comparison result is empty or inconsistent");
}

}  // namespace

Image heatmap_image(int width, int height, const std::vector<float>& values, const std::vector<uint8_t>& mask,
                    const HeatmapScale& scale) {
  if (width <= 0 || height <= 0 || values.size() != size_t(width) * height || mask.size() != values.size())
    fail("heatmap: ", values.size(), " values and ", mask.size(), " mask entries for ", width, "x", height, " pixels");
  Image img(width, height, 3);
  for (size_t i = 0; i < img.pixel_count(); ++i) {
    float* p = &img.pixels[i * 3];
    if (!mask[i]) {
      p[0] = p[1] = p[2] = kBackgroundGrey;
      continue;
    }
    Rgb c = viridis(scale.to_unit(values[i]));
    p[0] = c[0], p[1] = c[1], p[2] = c[2];
  }
  return img;
}

Image heatmap_image(const CompareResult& r, const HeatmapScale& scale) {
  check_result(r);
  return heatmap_image(r.width, r.height, r.relative_error, r.mask, scale);
}

FigureLayout figure_layout(int w, int h, int panels) {
  if (w <= 0 || h <= 0) fail("figure: image size ", w, "x", h, " is empty");
  if (panels < 1 || panels > 3) fail("figure: 1 to 3 panels, not ", panels);
  FigureLayout L;
  L.panels = panels;
  int longest = std::max(w, h);
  int smallest = panels == 1 ? 400 : 300, largest = panels == 1 ? 1200 : 600;
  if (longest < smallest) L.scale = std::ceil(double(smallest) / longest);
  else if (longest > largest) L.scale = double(largest) / longest;
  L.panel_w = int(std::lround(w * L.scale));
  L.panel_h = int(std::lround(h * L.scale));
  L.panel_y = panels == 1 ? kTop1 : kTop3;  // several panels: room for their titles
  for (int k = 0; k < panels; ++k) L.panel_x[k] = kMarginLeft + k * (L.panel_w + kPanelGap);
  // The x range is in image pixels, so the panels' pitch in PNG pixels is exactly
  // (w + gap / scale) × scale = panel_w + gap only when panel_w = w × scale: keep the scale exact.
  L.scale = double(L.panel_w) / w;
  L.colorbar_x = L.panel_x[panels - 1] + L.panel_w + kColorbarGap;
  L.colorbar_w = kColorbarW;
  L.width = std::max(L.colorbar_x + kColorbarW + kColorbarLabels, kMinWidth);
  L.height = L.panel_y + L.panel_h + kBottom;
  return L;
}

void write_heatmap_png(const std::string& png_path, const CompareResult& r,
                       const HeatmapScale& scale, const FigureText& text) {
  check_result(r);
  FigureLayout L = figure_layout(r.width, r.height, 1);
  write_figure(png_path, L, r.width, r.height, {image_bytes(heatmap_image(r, scale))}, scale,
               text.title.empty() ? default_title(r) : text.title, {},
               text.caption.empty() ? caption(r, scale) : text.caption);
}

void write_side_by_side_png(const std::string& png_path, const Image& reference,
                            const Image& compressed, const CompareResult& r,
                            const HeatmapScale& scale, float exposure, const FigureText& text) {
  check_result(r);
  for (const Image* im : {&reference, &compressed})
    if (im->width != r.width || im->height != r.height ||
        im->pixels.size() != im->pixel_count() * size_t(im->channels) || im->channels < 3)
      fail(png_path, ": side-by-side images must be ", r.width, "x", r.height,
           " like the comparison, got ", im->width, "x", im->height);
  FigureLayout L = figure_layout(r.width, r.height, 3);
  write_figure(png_path, L, r.width, r.height,
               {tone_mapped_bytes(reference, exposure), tone_mapped_bytes(compressed, exposure),
                image_bytes(heatmap_image(r, scale))},
               scale, text.title.empty() ? default_title(r) : text.title,
               {text.reference_title + " (A)", text.compressed_title + " (B)", text.heatmap_title},
               text.caption.empty() ? caption(r, scale) : text.caption);
}

std::string bias_caption(const BiasResult& r, const HeatmapScale& scale) {
  std::ostringstream cap;
  cap << "B = " << base_name(r.other_name) << " against A = " << base_name(r.reference_name) << " (independent renders), "
      << r.all.count << " object pixels\n"
      << "compression error (rel. RMS, noise removed) " << pct(r.all.bias_rms()) << " [" << pct(r.all.bias_rms_lo())
      << ", " << pct(r.all.bias_rms_hi()) << "];  observed " << pct(r.all.observed_rms()) << ",  noise "
      << pct(r.all.noise_rms()) << "\n"
      << "per pixel ((B-A)^2 - Var A - Var B) / A^2, mean over " << 2 * r.map_radius + 1 << "x" << 2 * r.map_radius + 1
      << " object pixels, square root;  colour " << scale.rule;
  return cap.str();
}

void write_bias_maps_png(const std::string& png_path, const BiasResult& r, const HeatmapScale& scale,
                         const std::string& title) {
  FigureLayout L = figure_layout(r.width, r.height, 2);
  write_figure(png_path, L, r.width, r.height,
               {image_bytes(heatmap_image(r.width, r.height, r.bias_map, r.mask, scale)),
                image_bytes(heatmap_image(r.width, r.height, r.noise_map, r.mask, scale))},
               scale, title.empty() ? "compression error apart from Monte-Carlo noise" : title,
               {"compression error (noise removed)", "noise floor (A and B together)"}, bias_caption(r, scale));
}

}  // namespace facet::analysis
