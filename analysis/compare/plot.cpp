// gnuplot line plots (see plot.h).
#include "analysis/compare/plot.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "brdf/util/error.h"
#include "analysis/compare/gnuplot.h"

namespace facet::analysis {

namespace fs = std::filesystem;

namespace {

void check(const std::string& png, const LinePlot& p) {
  if (p.series.empty()) fail(png, ": a plot needs at least one series");
  if (p.width < 100 || p.height < 100 || p.width > 8000 || p.height > 8000)
    fail(png, ": plot size ", p.width, "x", p.height, " outside 100..8000 pixels");
  for (const auto& s : p.series) {
    if (s.x.size() != s.y.size())
      fail(png, ": series '", s.name, "' has ", s.x.size(), " x values but ", s.y.size(), " y values");
    if (s.x.empty()) fail(png, ": series '", s.name, "' has no points");
    for (size_t i = 0; i < s.x.size(); ++i) {
      for (int axis = 0; axis < 2; ++axis) {
        double v = axis ? s.y[i] : s.x[i];
        const char* a = axis ? "y" : "x";
        if (!std::isfinite(v)) fail(png, ": series '", s.name, "' ", a, "[", i, "] is ", v);
        if ((axis ? p.log_y : p.log_x) && !(v > 0.0))
          fail(png, ": series '", s.name, "' ", a, "[", i, "] = ", v, " cannot be shown on a log axis");
      }
    }
  }
  for (const auto& l : p.levels) {
    if (!std::isfinite(l.y)) fail(png, ": level '", l.name, "' is ", l.y);
    if (p.log_y && !(l.y > 0.0)) fail(png, ": level '", l.name, "' = ", l.y, " cannot be shown on a log axis");
  }
  for (const auto& m : p.marks_x) {
    if (!std::isfinite(m.x)) fail(png, ": vertical mark '", m.name, "' is at ", m.x);
    if (p.log_x && !(m.x > 0.0)) fail(png, ": vertical mark '", m.name, "' at ", m.x, " cannot be shown on a log axis");
  }
  for (const auto& l : p.labels) {
    if (!std::isfinite(l.x) || !std::isfinite(l.y)) fail(png, ": label '", l.text, "' is at (", l.x, ", ", l.y, ")");
    if ((p.log_x && !(l.x > 0.0)) || (p.log_y && !(l.y > 0.0)))
      fail(png, ": label '", l.text, "' at (", l.x, ", ", l.y, ") cannot be shown on a log axis");
  }
}

}  // namespace

void write_line_plot(const std::string& png_path, const LinePlot& p) {
  check(png_path, p);
  fs::path png = fs::absolute(png_path);
  fs::path dir = png.parent_path();
  std::string stem = png.stem().string();
  std::string dat = stem + ".dat", gp = stem + ".gp";

  // Data: one block per series (gnuplot `index k`), blocks separated by two blank lines.
  std::ostringstream d;
  d.precision(17);
  for (size_t k = 0; k < p.series.size(); ++k) {
    d << (k ? "\n\n" : "") << "# series " << k << ": " << p.series[k].name << "\n# x y\n";
    for (size_t i = 0; i < p.series[k].x.size(); ++i) d << p.series[k].x[i] << " " << p.series[k].y[i] << "\n";
  }

  std::ostringstream g;
  g << "# facet plot: " << p.title << "\n"
    << "# Re-make " << png.filename().string() << " with: gnuplot " << gp
    << " (in this folder; data in " << dat << ")\n"
    << "if (!exists(\"outfile\")) outfile = " << gnuplot_path(png.filename().string()) << "\n"
    << "set terminal pngcairo size " << p.width << "," << p.height
    << " noenhanced font 'Sans,11' background rgb 'white'\n"
    << "set output outfile\n"
    << "set title " << gnuplot_text(p.title) << "\n"
    << "set xlabel " << gnuplot_text(p.x_label) << "\n"
    << "set ylabel " << gnuplot_text(p.y_label) << "\n"
    << "set key " << p.key << " box opaque spacing 1.2 Left reverse\n"
    << "set grid xtics ytics mxtics mytics lt 1 lc rgb '#c8c8c8' lw 1, lt 1 lc rgb '#ececec' lw 1\n"
    << "set format x '%g'\nset format y '%g'\n";
  if (p.log_x) g << "set logscale x\n";
  if (p.log_y) g << "set logscale y\n";
  for (const auto& l : p.labels)
    g << "set label " << gnuplot_text(l.text) << " at " << l.x << "," << l.y << " offset 0.8,0.6 front\n";
  // Vertical marks span the plot (graph coordinates in y), named beside the line; the x range
  // is widened to hold them (gnuplot's autoscale only looks at the data).
  if (!p.marks_x.empty()) {
    double lo = p.marks_x.front().x, hi = lo;
    for (const auto& m : p.marks_x) lo = std::min(lo, m.x), hi = std::max(hi, m.x);
    for (const auto& sr : p.series)
      for (double x : sr.x) lo = std::min(lo, x), hi = std::max(hi, x);
    if (p.log_x) g << "set xrange [" << lo / 1.4 << ":" << hi * 1.4 << "]\n";
    else {
      const double pad = hi > lo ? 0.05 * (hi - lo) : 1.0;
      g << "set xrange [" << lo - pad << ":" << hi + pad << "]\n";
    }
  }

  for (const auto& m : p.marks_x)
    g << "set arrow from " << m.x << ", graph 0 to " << m.x << ", graph 1 nohead dt 4 lw 2 lc rgb '#2c7fb8' back\n"
      << "set label " << gnuplot_text(m.name) << " at " << m.x << ", graph 0.04 rotate by 90 offset -0.8,0 left tc rgb '#2c7fb8'\n";
  g << "plot ";
  // Six point shapes against gnuplot's eight colours: no two of the first 24 series look alike.
  const int shapes[6] = {5, 7, 9, 11, 13, 4};
  for (size_t k = 0; k < p.series.size(); ++k)
    g << (k ? ", \\\n     " : "") << gnuplot_path(dat) << " index " << k << " using 1:2 with "
      << (!p.series[k].joined ? "points pt " + std::to_string(shapes[k % 6]) + " ps 1.6"
          : p.points          ? "linespoints pt " + std::to_string(shapes[k % 6]) + " ps 1.2"
                              : std::string("lines"))
      << " lw 2 title " << gnuplot_text(p.series[k].name);
  for (size_t k = 0; k < p.levels.size(); ++k)
    g << ", \\\n     " << p.levels[k].y << " with lines dt " << 2 + k % 3 << " lw 2 lc rgb '"
      << (k % 2 ? "#555555" : "#c0392b") << "' title " << gnuplot_text(p.levels[k].name);
  g << "\n";

  write_text_file_atomic((dir / dat).string(), d.str());
  write_text_file_atomic((dir / gp).string(), g.str());
  run_gnuplot_to_png((dir / gp).string(), png.string(), "cd " + gnuplot_path(dir.string()));
}

void write_error_vs_time_plot(const std::string& png_path, const std::vector<PlotSeries>& series,
                              const std::string& title, const std::string& y_label,
                              const std::vector<PlotLevel>& levels) {
  LinePlot p;
  p.title = title;
  p.x_label = "wall time [s]";
  p.y_label = y_label;
  p.log_x = p.log_y = true;
  p.series = series;
  p.levels = levels;
  write_line_plot(png_path, p);
}

}  // namespace facet::analysis
