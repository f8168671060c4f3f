// `facet measure`, `info`, `fit` and `eval` through the executable on a tiny measured file
// (the "small" acquisition preset, ~80 KB): the files they write, what they print, and bad
// input — a truncated .bsdf or .fbrdf, a few stray bytes, a malformed direction pair — failing
// with the file named and no output file left behind.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "brdf/measured_file.h"
#include "brdf/util/error.h"
#include "facet_cli.h"
#include "support/test_paths.h"

using namespace facet;
using Catch::Contains;
using Strings = std::vector<std::string>;
namespace fs = std::filesystem;

namespace {

/// `facet measure` of an isotropic GGX gold conductor into dir/name.
void measure_gold(const std::string& dir, const std::string& name) {
  auto r = test::run_facet({"measure", "--model", "ggx_conductor", "--param", "alpha=0.3", "--param", "metal=gold",
                            "--preset", "small", "--isotropic", "-o", name},
                           dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
}

/// The first `bytes` bytes of `from`, written to `to`.
void truncate_copy(const std::string& from, const std::string& to, uintmax_t bytes) {
  fs::copy_file(from, to, fs::copy_options::overwrite_existing);
  fs::resize_file(to, bytes);
}

}  // namespace

TEST_CASE("facet measure, info, fit: a tiny measured file end to end", "[app]") {
  std::string dir = test::scratch_dir("cli_fit");
  measure_gold(dir, "gold.bsdf");

  auto info = test::run_facet({"info", "gold.bsdf"}, dir);
  INFO(info.err);
  REQUIRE(info.status == 0);
  CHECK_THAT(info.out, Contains("RGL measured BSDF") && Contains("gold.bsdf") && Contains("isotropic"));

  auto fit = test::run_facet({"fit", "gold.bsdf", "-o", "gold.fbrdf", "--report", "rep", "--validation-pairs", "1024"}, dir);
  INFO(fit.err);
  REQUIRE(fit.status == 0);
  CHECK_THAT(fit.out, Contains("wrote       gold.fbrdf") && Contains("ratio"));
  CHECK(test::folder_entries(dir) == Strings{"gold.bsdf", "gold.fbrdf", "rep"});
  CHECK(test::folder_entries(dir + "/rep") == Strings{"fit_bands.csv", "fit_report.json", "fit_trace.csv"});
  CHECK(fs::file_size(dir + "/gold.fbrdf") < fs::file_size(dir + "/gold.bsdf"));

  auto both = test::run_facet({"info", "gold.fbrdf", "gold.bsdf"}, dir);
  INFO(both.err);
  REQUIRE(both.status == 0);
  CHECK_THAT(both.out, Contains("facet compressed BRDF (.fbrdf)") && Contains("RGL measured BSDF"));

  // A truncated .fbrdf: info and eval fail naming it.
  truncate_copy(dir + "/gold.fbrdf", dir + "/cut.fbrdf", fs::file_size(dir + "/gold.fbrdf") / 2);
  for (const Strings& args : {Strings{"info", "cut.fbrdf"}, Strings{"eval", "cut.fbrdf", "gold.bsdf"}}) {
    auto r = test::run_facet(args, dir);
    INFO(args[0] << ": " << r.err);
    CHECK(r.status == 1);
    CHECK_THAT(r.err, Contains("cut.fbrdf"));
  }
}

TEST_CASE("facet info and fit on a truncated .bsdf: an error naming it, no output", "[app]") {
  std::string dir = test::scratch_dir("cli_truncated");
  measure_gold(dir, "full.bsdf");
  // Cut inside the header (a few bytes past the magic), inside the field table, and inside
  // the data: three different places where the reader must notice the file ends too early.
  const uintmax_t size = fs::file_size(dir + "/full.bsdf");
  for (uintmax_t bytes : {uintmax_t(14), uintmax_t(100), size / 2, size - 1}) {
    INFO("cut to " << bytes << " of " << size << " bytes");
    truncate_copy(dir + "/full.bsdf", dir + "/cut.bsdf", bytes);
    auto info = test::run_facet({"info", "cut.bsdf"}, dir);
    INFO(info.err);
    CHECK(info.status == 1);
    CHECK_THAT(info.err, Contains("cut.bsdf"));
    auto fit = test::run_facet({"fit", "cut.bsdf", "-o", "cut.fbrdf", "--report", "rep"}, dir);
    INFO(fit.err);
    CHECK(fit.status == 1);
    CHECK_THAT(fit.err, Contains("cut.bsdf"));
    CHECK(test::folder_entries(dir) == Strings{"cut.bsdf", "full.bsdf"});  // no .fbrdf, report or temporary
  }
}

TEST_CASE("facet info and fit on a few stray bytes: not a material file", "[app]") {
  std::string dir = test::scratch_dir("cli_stray");
  test::write_bytes(dir + "/junk.bsdf", "tensor");
  for (const Strings& args : {Strings{"info", "junk.bsdf"}, Strings{"fit", "junk.bsdf", "-o", "junk.fbrdf"}}) {
    auto r = test::run_facet(args, dir);
    INFO(args[0] << ": " << r.err);
    CHECK(r.status == 1);
    CHECK_THAT(r.err, Contains("junk.bsdf") && Contains("not a measured BRDF file"));
  }
  auto missing = test::run_facet({"info", "nothing.bsdf"}, dir);
  CHECK(missing.status != 0);
  CHECK_THAT(missing.err, Contains("nothing.bsdf"));
  CHECK(test::folder_entries(dir) == Strings{"junk.bsdf"});
}

TEST_CASE("facet eval prints what the library evaluates, and names bad lines", "[app]") {
  std::string dir = test::scratch_dir("cli_eval");
  measure_gold(dir, "gold.bsdf");
  const std::vector<std::pair<Vec3, Vec3>> pairs{
      {{0, 0, 1}, {0, 0, 1}}, {{0.6f, 0, 0.8f}, {-0.6f, 0, 0.8f}}, {{0, 0.8f, 0.6f}, {0.28f, -0.96f, 0.f}}};
  std::string text = "# wi wo\n";
  for (const auto& [wi, wo] : pairs) {
    char line[200];
    std::snprintf(line, sizeof line, "%g %g %g %g %g %g\n", wi.x, wi.y, wi.z, wo.x, wo.y, wo.z);
    text += line;
  }
  test::write_bytes(dir + "/pairs.txt", text);
  auto r = test::run_facet({"eval", "gold.bsdf", "pairs.txt"}, dir);
  INFO(r.err);
  REQUIRE(r.status == 0);

  // The same file and directions through the library: %.9g round-trips every float, so the
  // printed values must equal the library's bit for bit.
  BrdfPtr brdf = load_measured(dir + "/gold.bsdf");
  std::istringstream out(r.out);
  std::string line;
  std::vector<std::vector<float>> rows;
  while (std::getline(out, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::vector<float> row;
    for (float v; ss >> v;) row.push_back(v);
    rows.push_back(row);
  }
  REQUIRE(rows.size() == pairs.size());
  std::vector<float> expect(brdf->bands().size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    brdf->eval_bands(normalize(pairs[i].first), normalize(pairs[i].second), expect);
    INFO("pair " << i);
    CHECK(rows[i] == expect);
  }
  CHECK(rows[0][0] > 0.f);  // normal incidence on gold reflects

  test::write_bytes(dir + "/bad.txt", "0 0 1 0 0 1\n0 0 1 0 0\n");
  auto bad = test::run_facet({"eval", "gold.bsdf", "bad.txt"}, dir);
  CHECK(bad.status == 1);
  CHECK_THAT(bad.err, Contains("bad.txt:2") && Contains("six numbers"));
  test::write_bytes(dir + "/long.txt", "0 0 2 0 0 1\n");
  auto not_unit = test::run_facet({"eval", "gold.bsdf", "long.txt"}, dir);
  CHECK(not_unit.status == 1);
  CHECK_THAT(not_unit.err, Contains("long.txt:1") && Contains("unit vectors"));
}
