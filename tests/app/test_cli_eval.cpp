// `facet eval` on bad input (issue 11): --lambda values that are not wavelengths or lie outside
// what the file covers, for every kind of file it reads (RGL spectral and RGB, MERL, spectral
// and RGB .fbrdf), and direction lines that are garbage, have the wrong number of fields, hold
// NaN, an infinity or a number beyond float, or a zero-length direction. Each is refused with
// exit 1 and one message naming the value, the file's range or the line, and prints nothing on
// stdout; the values at the ends of the range are accepted.
#include <catch2/catch.hpp>

#include "brdf/spectrum.h"
#include "compress/fbrdf_file.h"
#include "compress/presets.h"
#include "facet_cli.h"
#include "support/test_paths.h"

using namespace facet;
using Catch::Contains;
using Strings = std::vector<std::string>;

namespace {

/// A small factored model (preset grid, constant tables) with the given bands.
void write_tiny_fbrdf(const std::string& path, BandKind kind, std::vector<float> wavelengths) {
  compress::FactoredModel m;
  m.grid = compress::make_grid(4, 2, 4, 2, 4, true);
  m.kind = kind;
  m.wavelengths = std::move(wavelengths);
  for (size_t b = 0; b < m.wavelengths.size(); ++b) {
    compress::BandTables t;
    t.rho_d = 0.2f;
    t.rho_s = 0.1f;
    t.D.assign(m.grid.d_size(), 1.f);
    t.F.assign(size_t(m.grid.theta_d.n), 1.f);
    t.G.assign(size_t(m.grid.g.n), 1.f);
    t.G.back() = 0.f;
    m.bands.push_back(t);
  }
  compress::write_fbrdf(path, m, compress::Precision::F32, nullptr, "");
}

void check_refused(const test::CliResult& r, std::initializer_list<std::string> parts) {
  INFO(r.err);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("facet: error:"));
  for (const auto& p : parts) CHECK_THAT(r.err, Contains(p));
  CHECK(r.out.empty());
}

}  // namespace

TEST_CASE("facet eval: --lambda NaN, Inf, 0, negative or outside the file's range is refused, every file kind", "[app]") {
  std::string dir = test::scratch_dir("cli_eval_lambda");
  for (const Strings& m : {Strings{"measure", "--model", "ggx_conductor", "--param", "metal=gold", "--preset", "small",
                                   "--isotropic", "-o", "spectral.bsdf"},
                           Strings{"measure", "--model", "ggx_conductor", "--param", "metal=gold", "--preset", "small",
                                   "--isotropic", "--rgb", "-o", "rgb.bsdf"},
                           Strings{"measure", "--model", "plastic", "-o", "merl.binary"}}) {
    auto r = test::run_facet(m, dir);
    INFO(r.err);
    REQUIRE(r.status == 0);
  }
  write_tiny_fbrdf(dir + "/spectral.fbrdf", BandKind::Spectral, {450.f, 550.f, 650.f});
  write_tiny_fbrdf(dir + "/rgb.fbrdf", BandKind::Rgb, std::vector<float>(std::begin(kRgbNominal), std::end(kRgbNominal)));
  test::write_bytes(dir + "/pair.txt", "0 0 1 0.6 0 0.8\n");
  struct Kind {
    std::string file, range, below, above, lo, hi;
    std::vector<std::string> invalid;  // (each run costs ~0.5 s: every value on one kind)
  };
  // The small preset's spectral bands are 400–700 nm; RGB data are upsampled over 360–830 nm.
  const std::string rgb = "[360, 830] nm (RGB data";
  for (const Kind& k : {Kind{"spectral.bsdf", "[400, 700] nm (its 8 bands", "399", "701", "400", "700",
                             {"nan", "inf", "-inf", "0", "-5"}},
                        Kind{"rgb.bsdf", rgb, "359", "831", "360", "830", {"nan"}},
                        Kind{"merl.binary", rgb, "100", "2000", "360", "830", {"inf"}},
                        Kind{"spectral.fbrdf", "[450, 650] nm (its 3 bands", "449.5", "650.5", "450", "650", {"0"}},
                        Kind{"rgb.fbrdf", rgb, "359", "831", "360", "830", {"-5"}}}) {
    INFO(k.file);
    for (const std::string& bad : k.invalid)
      check_refused(test::run_facet({"eval", k.file, "pair.txt", "--lambda", bad}, dir),
                    {"--lambda " + bad + ": not a wavelength", k.file + " covers " + k.range});
    for (const std::string& out : {k.below, k.above})
      check_refused(test::run_facet({"eval", k.file, "pair.txt", "--lambda", "550", "--lambda", out}, dir),
                    {"--lambda " + out + " nm: outside what " + k.file + " covers, " + k.range});
    auto ok = test::run_facet({"eval", k.file, "pair.txt", "--lambda", k.lo, "--lambda", k.hi}, dir);
    INFO(ok.err);
    CHECK(ok.status == 0);
    CHECK_THAT(ok.out, Contains("# bands (nm): " + k.lo + " " + k.hi));
  }
}

TEST_CASE("facet eval: garbage, wrong field counts, NaN, Inf, beyond float and zero-length directions name the line", "[app]") {
  std::string dir = test::scratch_dir("cli_eval_lines");
  auto m = test::run_facet({"measure", "--model", "lambertian", "--preset", "small", "--isotropic", "-o", "l.bsdf"}, dir);
  REQUIRE(m.status == 0);
  const std::string good = "# a comment\n0 0 1 0.6 0 0.8\n\n";
  struct Case {
    std::string line, expect;
  };
  for (const Case& c : {Case{"hello world", "pairs.txt:4: expected six numbers (wi, wo: wix wiy wiz wox woy woz), got 2 fields"},
                        Case{"a b c d e f", "pairs.txt:4: field 1 'a' is not a number"},
                        Case{"0 0 1 0 0 1x", "pairs.txt:4: field 6 '1x' is not a number"},
                        Case{"0 0 1 0 0", "pairs.txt:4: expected six numbers (wi, wo: wix wiy wiz wox woy woz), got 5 fields"},
                        Case{"0 0 1 0 0 1 0", "got 7 fields"},
                        Case{"0 0 1 nan 0 1", "pairs.txt:4: field 4 'nan' is not a finite number"},
                        Case{"0 0 -inf 0 0 1", "pairs.txt:4: field 3 '-inf' is not a finite number"},
                        Case{"0 0 1 0 0 1e39", "pairs.txt:4: field 6 '1e39' is beyond float's range"},
                        Case{"0 0 0 0 0 1", "pairs.txt:4: wi (0, 0, 0) has zero length"},
                        Case{"0 0 1 0 0 0", "pairs.txt:4: wo (0, 0, 0) has zero length"},
                        Case{"0 0 1 0 0 2", "pairs.txt:4: wo (0, 0, 2) has length 2; wi and wo must be unit vectors"}}) {
    INFO(c.line);
    test::write_bytes(dir + "/pairs.txt", good + c.line + "\n" + good);
    check_refused(test::run_facet({"eval", "l.bsdf", "pairs.txt"}, dir), {c.expect});
  }
  test::write_bytes(dir + "/pairs.txt", good + good);
  auto ok = test::run_facet({"eval", "l.bsdf", "pairs.txt"}, dir);
  INFO(ok.err);
  CHECK(ok.status == 0);
}
