// `facet eval FILE [PAIRS]`: read direction pairs "wix wiy wiz wox woy woz" (unit vectors in
// the local frame, one pair a line, '#' comments allowed) from a file or stdin and print fr
// (without the cosine) for every native band of the material, one line per pair. For analytic
// or inspection use, --lambda picks wavelengths instead of the native bands.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "app/commands.h"
#include "app/material_files.h"
#include "brdf/util/error.h"

namespace facet::app {

void add_eval_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval", "evaluate fr for direction pairs read from a file or stdin");
  static std::string file, pairs = "-";
  static std::vector<float> lambdas;
  cmd->add_option("file", file, "material file")->required()->check(CLI::ExistingFile);
  cmd->add_option("pairs", pairs, "file of direction pairs (default: stdin)");
  cmd->add_option("--lambda", lambdas, "wavelengths (nm) to evaluate instead of the native bands");
  cmd->callback([] {
    BrdfPtr brdf = load_material_file(file);
    std::ifstream fin;
    std::istream* in = &std::cin;
    if (pairs != "-") {
      fin.open(pairs);
      if (!fin) fail(pairs, ": cannot open");
      in = &fin;
    }
    std::vector<float> lambda(lambdas.begin(), lambdas.end());
    bool native = lambda.empty();
    if (native) lambda.assign(brdf->bands().begin(), brdf->bands().end());
    if (lambda.empty()) fail(file, ": the material has no native bands; give --lambda");
    std::printf("# %s\n# bands (nm):", brdf->describe().c_str());
    for (float l : lambda) std::printf(" %g", l);
    std::printf("\n");
    std::vector<float> out(lambda.size());
    std::string line;
    int line_no = 0;
    while (std::getline(*in, line)) {
      ++line_no;
      auto hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      std::istringstream ss(line);
      float v[6];
      int n = 0;
      while (n < 6 && ss >> v[n]) ++n;
      if (n == 0) continue;
      std::string rest;
      if (n != 6 || (ss >> rest))
        fail(pairs == "-" ? "stdin" : pairs, ":", line_no, ": expected six numbers (wi, wo)");
      Vec3 wi{v[0], v[1], v[2]}, wo{v[3], v[4], v[5]};
      if (std::abs(length(wi) - 1) > 1e-3f || std::abs(length(wo) - 1) > 1e-3f)
        fail(pairs == "-" ? "stdin" : pairs, ":", line_no, ": wi and wo must be unit vectors");
      wi = normalize(wi);
      wo = normalize(wo);
      if (native) brdf->eval_bands(wi, wo, out);
      else brdf->eval(wi, wo, lambda, out);
      for (size_t k = 0; k < out.size(); ++k) std::printf(k ? " %.9g" : "%.9g", out[k]);
      std::printf("\n");
    }
  });
}

}  // namespace facet::app
