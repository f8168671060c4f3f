// Running gnuplot (Debian package gnuplot-nox, its pngcairo terminal) on a script file, plus
// the small file helpers the figure writers share: a scratch folder removed on exit, atomic
// text files, and quoting of strings for gnuplot scripts.
//
// The executable is `gnuplot` on PATH, or $FACET_GNUPLOT if set.
#pragma once

#include <string>

#include "brdf/util/atomic_file.h"
#include <utility>
#include <vector>

namespace facet::analysis {

/// A new empty folder under the system's temporary directory, removed with its content when
/// this goes out of scope.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};


/// A gnuplot single-quoted string literal for a file path (a quote in it doubled, as gnuplot
/// reads it). Throws facet::Error for a path holding a line break, which scripts cannot carry.
std::string gnuplot_path(const std::string& path);
/// A gnuplot double-quoted string literal for a title or label (\ and " escaped; the
/// terminal is set `noenhanced`, so _ and ^ print as themselves).
std::string gnuplot_text(const std::string& text);

/// Run `gnuplot -e "<set_commands>" SCRIPT`, stdin from /dev/null, stdout and stderr captured.
/// Throws facet::Error naming the command when gnuplot cannot be started (with how to install
/// it) or exits with a non-zero status (with the end of its output).
void run_gnuplot(const std::string& script, const std::string& set_commands = "");

/// Run a script that writes its PNG to the gnuplot variable `outfile`: it is pointed at a
/// temporary file next to `png_path`, checked to be a non-empty file, and renamed into place,
/// so a failed run leaves no half-written PNG. `pre` runs before (e.g. "cd '/dir'").
void run_gnuplot_to_png(const std::string& script, const std::string& png_path,
                        const std::string& pre = "");

}  // namespace facet::analysis
