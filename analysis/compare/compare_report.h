// Image-comparison results — the raw comparison (image_compare.h) and the compression error
// apart from noise (bias_estimate.h) — as JSON (nlohmann::json, for report.json) and as
// markdown tables (for report.md and the terminal).
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "analysis/compare/bias_estimate.h"
#include "analysis/compare/error_stats.h"
#include "analysis/compare/image_compare.h"

namespace facet::analysis {

using namespace facet::render;  // the layer below: images, renders, scenes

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

/// {"count", "compression_error_rms", "interval_95" [lo, hi], "mean_square", "mean_square_se",
/// "observed_rms", "noise_rms", "noise_rms_reference", "noise_rms_other", "significant"}.
void to_json(nlohmann::json& j, const BiasStats& s);
/// Names, floor, the method in words, "object" and (with grazing flags) "near_grazing", "rest".
void to_json(nlohmann::json& j, const BiasResult& r);
/// Markdown table, one row per pixel set: the compression error (relative RMS, noise removed)
/// with its 95 % interval, the observed difference and the noise, in percent.
std::string bias_markdown_table(const BiasResult& r);
/// How the estimate was made, in a few lines.
std::string describe_bias_method(const BiasResult& r);

}  // namespace facet::analysis
