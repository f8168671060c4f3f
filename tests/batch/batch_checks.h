// Checks shared by the `facet batch` tests (tests/app/test_cli_batch.cpp, which runs the plans'
// commands itself, and tests/batch/, which runs them through SLURM and GNU parallel): the
// summary table read back, and a split render's merge against a single render of all its
// samples.
#pragma once

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "renderer/image/image.h"

namespace facet::test {

/// A whole text file (empty if it cannot be read).
inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// summary/summary.csv as rows of column → value (the tests' fields hold no commas or quotes).
inline std::vector<std::map<std::string, std::string>> read_summary_csv(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in);
  auto split = [](const std::string& line) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    if (!line.empty() && line.back() == ',') f.push_back("");
    return f;
  };
  std::string line;
  std::getline(in, line);
  const auto head = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    auto f = split(line);
    REQUIRE(f.size() == head.size());
    std::map<std::string, std::string> r;
    for (size_t i = 0; i < f.size(); ++i) r[head[i]] = f[i];
    rows.push_back(r);
  }
  return rows;
}

/// The merged render of PLAN (merged/merged.exr) against `single_exr`, one render of all the samples
/// with the same seed, pixel by pixel. The bound is tests/app/test_cli_merge.cpp's, for N
/// parts: each part's mean is rounded to float (≤ 2^-24 relative) and enters with weight
/// n_i/n ≤ 1, and the merged and the single means are each rounded once more, so
/// |Δ| ≤ 2^-24·(Σ|part_i| + 2|single|); 2^-21·(Σ|part_i| + |single|) bounds that with room
/// (tests/renderer/test_render_merge.cpp derives the full bound, the double sums included).
inline void check_merge_matches_single(const std::string& plan, int parts, const std::string& single_exr,
                                       int64_t spp) {
  render::ImageMetadata meta;
  render::Image merged = render::read_image(plan + "/merged/merged.exr", &meta);
  render::Image single = render::read_image(single_exr);
  CHECK(meta["facet:spp"] == std::to_string(spp));
  CHECK(meta["facet:sample_ranges"] == "0-" + std::to_string(spp));
  CHECK(meta["facet:merged_parts"] == std::to_string(parts));
  std::vector<render::Image> part;
  for (int i = 0; i < parts; ++i) part.push_back(render::read_image(plan + "/parts/part-" + std::to_string(i) + ".exr"));
  REQUIRE(merged.pixels.size() == single.pixels.size());
  size_t bad = 0;
  bool lit = false;
  for (size_t i = 0; i < single.pixels.size(); ++i) {
    double sum = std::abs(single.pixels[i]);
    for (const auto& p : part) sum += std::abs(p.pixels[i]);
    bad += !(std::abs(double(merged.pixels[i]) - single.pixels[i]) <= 0x1p-21 * sum);
    lit |= single.pixels[i] > 0;
  }
  CHECK(lit);
  CHECK(bad == 0);
}

}  // namespace facet::test
