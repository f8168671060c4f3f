// Relative-error heatmaps: the per-pixel error coloured with viridis (background grey), and
// gnuplot figures of it with a labelled colour bar — alone, or beside the reference and the
// compressed render (tone-mapped alike) with titles.
#pragma once

#include <string>

#include "analysis/compare/bias_estimate.h"
#include "analysis/compare/colormap.h"
#include "analysis/compare/image_compare.h"
#include "renderer/image/image.h"

namespace facet::analysis {

using namespace facet::render;  // the layer below: images, renders, scenes

/// Grey of the masked background (display value), distinct from every viridis colour.
inline constexpr float kBackgroundGrey = 0.5f;

/// The error image coloured: RGB in display space [0, 1], masked pixels grey.
Image heatmap_image(const CompareResult& result, const HeatmapScale& scale);
/// The same of any per-pixel values (row-major, width × height) under a mask (1 = shown).
Image heatmap_image(int width, int height, const std::vector<float>& values, const std::vector<uint8_t>& mask,
                    const HeatmapScale& scale);

/// Where things lie in a figure PNG, in PNG pixels (x right, y down from the top-left).
struct FigureLayout {
  int width = 0, height = 0;  // the PNG
  double scale = 1.0;         // PNG pixels per image pixel
  int panel_x[3] = {0, 0, 0}; // left edge of each panel (heatmap alone: panel 0)
  int panel_y = 0;            // top edge of the panels
  int panel_w = 0, panel_h = 0;
  int colorbar_x = 0, colorbar_w = 0;  // the colour bar spans the panels' height
  int panels = 1;
};
/// The layout of a figure with `panels` panels (1: heatmap; 2: two maps; 3: side by side) for
/// images of width × height: images under 400 px (several panels: 300 px) are enlarged by an
/// integer factor, images over 1200 px (several panels: 600 px) reduced, so the figure stays
/// readable.
FigureLayout figure_layout(int width, int height, int panels);

struct FigureText {
  std::string title;             // above the figure; empty: a default naming the images
  std::string reference_title = "reference";
  std::string compressed_title = "compressed";
  std::string heatmap_title = "relative error";
  std::string caption;           // below the figure; empty: the comparison's figures and scale
};

/// The heatmap with a colour bar (tick values in percent, the scale rule in the caption) as a
/// PNG through gnuplot. Throws facet::Error if gnuplot is missing or fails, naming the command.
void write_heatmap_png(const std::string& png_path, const CompareResult& result,
                       const HeatmapScale& scale, const FigureText& text = {});

/// Reference | compressed | heatmap in one PNG: the renders tone-mapped alike (linear × 2^exposure,
/// sRGB curve, as write_png_srgb), titles above each panel, the colour bar at the right.
void write_side_by_side_png(const std::string& png_path, const Image& reference,
                            const Image& compressed, const CompareResult& result,
                            const HeatmapScale& scale, float exposure = 0.f,
                            const FigureText& text = {});

/// The compression error apart from noise beside the noise floor it is measured against
/// (bias_estimate.h: BiasResult::bias_map | noise_map), on one colour scale, with a caption
/// giving the object figures and saying how the maps were made.
void write_bias_maps_png(const std::string& png_path, const BiasResult& result, const HeatmapScale& scale,
                         const std::string& title = "");
/// That figure's caption (also for a side-by-side figure whose third panel is the bias map).
std::string bias_caption(const BiasResult& result, const HeatmapScale& scale);

}  // namespace facet::analysis
