// Relative-error heatmaps: the per-pixel error coloured with viridis (background grey), and
// gnuplot figures of it with a labelled colour bar — alone, or beside the reference and the
// compressed render (tone-mapped alike) with titles.
#pragma once

#include <string>

#include "renderer/compare/colormap.h"
#include "renderer/compare/image_compare.h"
#include "renderer/image/image.h"

namespace facet::render {

/// Grey of the masked background (display value), distinct from every viridis colour.
inline constexpr float kBackgroundGrey = 0.5f;

/// The error image coloured: RGB in display space [0, 1], masked pixels grey.
Image heatmap_image(const CompareResult& result, const HeatmapScale& scale);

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
/// The layout of a figure with `panels` panels (1: heatmap; 3: side by side) for images of
/// width × height: images under 400 px (side by side: 300 px) are enlarged by an integer
/// factor, images over 1200 px (side by side: 600 px) reduced, so the figure stays readable.
FigureLayout figure_layout(int width, int height, int panels);

struct FigureText {
  std::string title;             // above the figure; empty: a default naming the images
  std::string reference_title = "reference";
  std::string compressed_title = "compressed";
  std::string heatmap_title = "relative error";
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

}  // namespace facet::render
