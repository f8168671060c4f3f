// Image-comparison results as JSON (nlohmann::json, for report.json) and as a markdown table
// (for report.md and the terminal).
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "renderer/compare/error_stats.h"
#include "renderer/compare/image_compare.h"

namespace facet::render {

/// {"count", "mean", "median", "p95", "p99", "max", "rmse", "relative_rmse", "psnr_db",
/// "mean_reference_luminance"}; errors as fractions; psnr_db is null when the images agree
/// exactly (infinite PSNR). An empty set is {"count": 0}.
void to_json(nlohmann::json& j, const ErrorStats& s);
/// Names, size, mask, floor, PSNR peak, and the statistics: "object", and when grazing flags
/// were given "near_grazing" and "rest" (with "grazing_rule").
void to_json(nlohmann::json& j, const CompareResult& r);

/// Markdown table, one row per pixel set (object; near grazing; rest), errors in percent.
std::string markdown_table(const CompareResult& r);
/// Two or three lines saying how the numbers were made (mask, floor, PSNR peak).
std::string describe_method(const CompareResult& r);

}  // namespace facet::render
