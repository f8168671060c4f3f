// The subcommands of the `facet` executable; each lives in its own app/cmd_<name>.cpp and
// registers itself on the CLI11 app with its options and a callback.
#pragma once

#include <CLI/CLI.hpp>

namespace facet::app {

void add_measure_command(CLI::App& app);  // virtual acquisition → .bsdf / .binary
void add_info_command(CLI::App& app);     // describe any material file
void add_eval_command(CLI::App& app);     // fr for direction pairs from a file or stdin
void add_fit_command(CLI::App& app);      // compress a BRDF → .fbrdf
void add_export_command(CLI::App& app);   // any material → RGL .bsdf / MERL .binary
void add_pack_command(CLI::App& app);     // RGL .bsdf ↔ spectral pack
void add_render_command(CLI::App& app);   // render a scene
void add_merge_command(CLI::App& app);    // merge renders of disjoint sample ranges
void add_compare_command(CLI::App& app);  // relative-error heatmap of two images
void add_run_command(CLI::App& app);      // the main job: fit, render both, compare, report
void add_batch_command(CLI::App& app);    // many fits / a split render as scheduler jobs

/// A --threads value as the command will use it: 0 stays 0 (every core); more than the
/// machine's cores is capped at them, with a note on stderr naming the option and the value.
int capped_threads(int requested, const char* option = "--threads");

}  // namespace facet::app
