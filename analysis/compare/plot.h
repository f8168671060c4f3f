// Line plots as PNG through gnuplot: error against wall time (log-log) with named series, and
// generic x-y line plots (e.g. a fit's error per sweep against time). Next to each PNG the
// data (<stem>.dat) and the script (<stem>.gp) are kept, so `gnuplot <stem>.gp` in that folder
// re-makes <stem>.png.
#pragma once

#include <string>
#include <vector>

namespace facet::analysis {

struct PlotSeries {
  std::string name;           // the legend entry
  std::vector<double> x, y;   // same length, at least one point
  bool joined = true;         // false: points only, not joined by lines
};

/// A horizontal line across the plot (dashed), e.g. an error level a series is read against.
struct PlotLevel {
  std::string name;  // the legend entry
  double y = 0;
};

/// A vertical line (dashed) at x, e.g. a reference size a frontier is read against.
struct PlotMarkX {
  std::string name;  // the legend entry
  double x = 0;
};

/// A text label at a data point (e.g. the preset a frontier point stands for).
struct PlotLabel {
  std::string text;
  double x = 0, y = 0;
};

struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<PlotLevel> levels;
  std::vector<PlotMarkX> marks_x;
  std::vector<PlotLabel> labels;
  bool log_x = false, log_y = false;
  bool points = true;         // points + lines; false: lines only
  std::string key = "inside right top";  // gnuplot's `set key` placement (e.g. "below")
  int width = 900, height = 600;
  std::vector<PlotSeries> series;
};

/// Write plot.png (and plot.gp, plot.dat beside it). Throws facet::Error naming the series and
/// the point for: no series, an empty series, x and y of different lengths, NaN/Inf values,
/// values <= 0 on a log axis (levels, vertical marks and labels alike); and when gnuplot is missing or fails (naming the
/// command).
void write_line_plot(const std::string& png_path, const LinePlot& plot);

/// Log-log "relative error against wall time": x in seconds, y a relative error (fraction),
/// one series per configuration (e.g. "measured", "compressed").
void write_error_vs_time_plot(const std::string& png_path, const std::vector<PlotSeries>& series,
                              const std::string& title = "relative error against wall time",
                              const std::string& y_label = "relative error",
                              const std::vector<PlotLevel>& levels = {});

}  // namespace facet::analysis
