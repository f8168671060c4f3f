// `facet run`, the main job (issue 5): for every measured material a scene uses, fit it — or
// reuse the cached .fbrdf when the input file's content, the preset and the sensor range are
// unchanged — then render the scene with the measured material (reference) and with the
// compressed one, compare them pixel by pixel, sweep samples per pixel for both to measure
// error against run time, and write images, figures, plots, report.md and report.json.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace facet::analysis {

struct RunOptions {
  std::string scene;              ///< scene file
  std::string out_dir = "out/run";  ///< written all or nothing (staged beside it, then swapped in)
  std::string cache_dir;          ///< fits cached by content hash; empty: <out_dir>/cache
  std::string preset = "default"; ///< compression preset
  int spp = -1;                   ///< spp of the reference and compressed images (−1: the scene's)
  int truth_spp = -1;             ///< the high-spp measured render the sweep is measured
                                  ///< against (−1: 4 × spp)
  int sweep_max_spp = -1;         ///< sweep 1, 2, 4, … up to this (−1: spp)
  std::string frontier;           ///< presets of a size–error frontier ("all" or a list; empty: none)
  int threads = 0;                ///< 0: every core
  int width = -1, height = -1;    ///< film resolution override (−1: the scene's)
  bool progress = true;
};

/// Run the whole job; returns report.json's content. Throws facet::Error on bad input.
nlohmann::json run_scene(const RunOptions& options);

}  // namespace facet::analysis
