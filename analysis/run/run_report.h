// report.md and report.json of `facet run`: the fit figures (sizes, ratio, BRDF-space error,
// times), the two renders, the image comparison (object, near grazing, rest), the spp sweep
// (error against run time) and links to every image and plot.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace facet::analysis {

/// Write DIR/report.json (the whole record) and DIR/report.md (for people), atomically.
void write_run_report(const std::string& dir, const nlohmann::json& report);
/// The markdown text of report.md.
std::string run_report_markdown(const nlohmann::json& report);

}  // namespace facet::analysis
