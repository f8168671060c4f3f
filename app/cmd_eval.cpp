// `facet eval FILE [PAIRS]`: read direction pairs "wix wiy wiz wox woy woz" (unit vectors in
// the local frame, one pair a line, '#' comments allowed) from a file or stdin and print fr
// (without the cosine) for every native band of the material, one line per pair. For analytic
// or inspection use, --lambda picks wavelengths instead of the native bands.
// What is refused, before anything is printed for it: a --lambda that is not a finite positive
// number or lies outside the wavelengths the file can answer for (a spectral file: its first to
// last band, nothing is extrapolated; RGB data — RGL RGB, MERL, RGB .fbrdf — the range where
// their channels are upsampled to spectra, kRgbLambdaMin–kRgbLambdaMax of brdf/spectrum.h); a
// line that is not six numbers, holds a NaN, an infinity or a number beyond float, or a
// direction that is not of unit length (zero included). Errors name the line and the value.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <utility>
#include <vector>

#include "app/commands.h"
#include "compress/compress.h"
#include "brdf/spectrum.h"
#include "brdf/util/error.h"

namespace facet::app {

namespace {

/// One number of a pair line: the whole token, finite within float.
float parse_component(const std::string& tok, const std::string& where, int field) {
  const char* s = tok.c_str();
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(s, &end);
  if (end == s || *end != '\0')
    fail(where, ": field ", field, " '", tok, "' is not a number (expected six numbers: wix wiy wiz wox woy woz)");
  if (!std::isfinite(v)) fail(where, ": field ", field, " '", tok, "' is not a finite number");
  if (errno == ERANGE || std::abs(v) > 3.4e38)
    fail(where, ": field ", field, " '", tok, "' is beyond float's range (|v| <= 3.4e38)");
  return float(v);
}

/// A unit direction from three fields; `name` is "wi" or "wo".
Vec3 parse_direction(const float* v, const std::string& where, const char* name) {
  Vec3 w{v[0], v[1], v[2]};
  float len = length(w);
  if (!(len > 0.f)) fail(where, ": ", name, " (", w.x, ", ", w.y, ", ", w.z, ") has zero length; wi and wo must be unit vectors");
  if (std::abs(len - 1.f) > 1e-3f)
    fail(where, ": ", name, " (", w.x, ", ", w.y, ", ", w.z, ") has length ", len, "; wi and wo must be unit vectors");
  return normalize(w);
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval", "evaluate fr for direction pairs read from a file or stdin");
  static std::string file, pairs = "-";
  static std::vector<float> lambdas;
  cmd->add_option("file", file, "material file")->required()->check(CLI::ExistingFile);
  cmd->add_option("pairs", pairs, "file of direction pairs (default: stdin)");
  cmd->add_option("--lambda", lambdas, "wavelengths (nm) to evaluate instead of the native bands");
  cmd->callback([] {
    BrdfPtr brdf = compress::load_material_file(file);
    check_wavelengths(*brdf, lambdas, file, "--lambda");
    std::vector<float> lambda(lambdas.begin(), lambdas.end());
    bool native = lambda.empty();
    if (native) lambda.assign(brdf->bands().begin(), brdf->bands().end());
    if (lambda.empty()) fail(file, ": the material has no native bands; give --lambda");
    std::ifstream fin;
    std::istream* in = &std::cin;
    if (pairs != "-") {
      fin.open(pairs);
      if (!fin) fail(pairs, ": cannot open");
      in = &fin;
    }
    // Every line is checked before the first is evaluated: a bad line prints nothing.
    const std::string source = pairs == "-" ? "stdin" : pairs;
    std::vector<std::pair<Vec3, Vec3>> dirs;
    std::string line;
    int line_no = 0;
    while (std::getline(*in, line)) {
      ++line_no;
      auto hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      std::istringstream ss(line);
      std::vector<std::string> tokens;
      for (std::string t; ss >> t;) tokens.push_back(t);
      if (tokens.empty()) continue;
      const std::string where = str(source, ":", line_no);
      if (tokens.size() != 6)
        fail(where, ": expected six numbers (wi, wo: wix wiy wiz wox woy woz), got ", tokens.size(), " fields");
      float v[6];
      for (int k = 0; k < 6; ++k) v[k] = parse_component(tokens[size_t(k)], where, k + 1);
      dirs.emplace_back(parse_direction(v, where, "wi"), parse_direction(v + 3, where, "wo"));
    }
    std::printf("# %s\n# bands (nm):", brdf->describe().c_str());
    for (float l : lambda) std::printf(" %g", l);
    std::printf("\n");
    std::vector<float> out(lambda.size());
    for (const auto& [wi, wo] : dirs) {
      if (native) brdf->eval_bands(wi, wo, out);
      else brdf->eval(wi, wo, lambda, out);
      for (size_t k = 0; k < out.size(); ++k) std::printf(k ? " %.9g" : "%.9g", out[k]);
      std::printf("\n");
    }
  });
}

}  // namespace facet::app
