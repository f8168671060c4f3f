// `facet export`'s round trip (brdf/measured_writer.h): a compressed material written as an RGL
// .bsdf by virtual acquisition and read back reproduces the compressed model at the nodes the
// acquisition measured, to float precision (the reader's ndf/(4σ) undoes the acquisition's 4σ/D:
// nothing is interpolated there); between them the error is the acquisition's interpolation
// (it falls with the grid, second order, and is that of the analytic model it was fitted to);
// RGB stays RGB; an RGL file re-exported keeps its parameterisation; MERL holds a spectral
// input's colour at its bin centres, a MERL input's values and holes exactly; an anisotropic
// material is refused as MERL.
#include <catch2/catch.hpp>

#include <cmath>

#include "brdf/measured_writer.h"
#include "brdf/merl/merl_brdf.h"
#include "brdf/model_registry.h"
#include "brdf/rgl/acquisition.h"
#include "brdf/rgl/tensor_file.h"
#include "brdf/rgl_test_models.h"  // tests/brdf/: relative_error
#include "brdf/spectrum.h"
#include "compress/compress.h"
#include "support/acquisition_nodes.h"
#include "support/test_paths.h"
#include "test_models.h"

using namespace facet;

namespace {

std::shared_ptr<const compress::FactoredBrdf> fitted_ggx(const std::string& preset, float ax, float ay) {
  test::TestGgx ggx;
  ggx.ax = ax;
  ggx.ay = ay;
  compress::FitOptions o;
  o.preset = preset;
  o.wavelengths = {450.f, 550.f, 650.f};
  o.progress = false;
  o.validation_pairs = 0;
  return compress::fit_brdf(ggx, o).brdf;
}

}  // namespace

TEST_CASE("export: a compressed material as RGL .bsdf reads back equal at the measured nodes", "[export]") {
  const std::string dir = test::scratch_dir("export_rgl");
  auto m = fitted_ggx("tiny", 0.15f, 0.3f);
  MeasuredWriteOptions o = export_options(*m, "ggx.fbrdf", dir + "/x.bsdf", "small");
  o.progress = false;
  MeasuredWriteResult r = write_measured(*m, dir + "/x.bsdf", o);
  CHECK(r.layout == "spectral anisotropic, 8 phi_i x 6 theta_i, 3 bands");
  TensorFile f(dir + "/x.bsdf");
  RglTables t = read_rgl_tables(f, {});
  CHECK(t.wavelengths == std::vector<float>{450.f, 550.f, 650.f});
  CHECK(test::node_error(RglBrdf(t, "x"), *m, t) < 2e-3);
}

TEST_CASE("export: between the nodes the error is the acquisition's interpolation, shrinking with its grid", "[export]") {
  auto m = fitted_ggx("tiny", 0.5f, 0.35f);
  MeasuredWriteOptions o = export_options(*m, "ggx.fbrdf", "x.bsdf", "small");
  AcquisitionSettings coarse = acquisition_preset("small", false, false), fine = coarse;
  coarse.wavelengths = fine.wavelengths = o.wavelengths;
  coarse.progress = fine.progress = false;
  fine.n_phi_i = 2 * coarse.n_phi_i - 1;
  fine.n_theta_i = 2 * coarse.n_theta_i - 1;
  fine.data_res = 2 * coarse.data_res - 1;
  fine.vndf_res = 2 * coarse.vndf_res - 1;
  fine.ndf_theta = fine.ndf_phi = 2 * coarse.ndf_theta - 1;
  const float cos80 = std::cos(80.f * kPi / 180.f);
  auto ec = test::relative_error(RglBrdf(acquire_rgl(*m, coarse), "c"), *m, 20000, o.wavelengths, 5, cos80);
  auto ef = test::relative_error(RglBrdf(acquire_rgl(*m, fine), "f"), *m, 20000, o.wavelengths, 5, cos80);
  test::TestGgx ggx;
  ggx.ax = 0.5f, ggx.ay = 0.35f;
  auto ea = test::relative_error(RglBrdf(acquire_rgl(ggx, coarse), "a"), ggx, 20000, o.wavelengths, 5, cos80);
  INFO("small: median " << ec.median << " p99 " << ec.p99 << "; refined: median " << ef.median << " p99 "
                        << ef.p99 << "; the analytic model itself at small: median " << ea.median << " p99 " << ea.p99);
  // Second-order interpolation would cut the error fourfold; 2x, as the acquisition's own test
  // asks (tests/brdf/test_acquisition.cpp), leaves room for the model's own kinks (its tables
  // are piecewise linear). Measured 3.5x (median) and 2.4x (p99).
  CHECK(ef.median < 0.5 * ec.median);
  CHECK(ef.p99 < 0.5 * ec.p99);
  // And no worse than the acquisition of the analytic model it was fitted to, at the same grid,
  // within 2x (measured 2.7 % against 1.7 % median, 0.26 against 0.28 p99): the placement of the
  // nodes by the model's own retro-reflection (FactoredBrdf::ndf) serves it as the analytic
  // NDF serves the analytic model.
  CHECK(ec.median < 2 * ea.median);
  CHECK(ec.p99 < 2 * ea.p99);
}

TEST_CASE("export: RGB and isotropic materials, an RGL file re-exported, MERL", "[export]") {
  const std::string dir = test::scratch_dir("export_kinds");
  SECTION("an RGB compressed material: an RGB file, equal at its nodes") {
    test::TestGgx ggx;
    ggx.ax = 0.2f, ggx.ay = 0.3f;
    RglTables src = acquire_rgl(ggx, [] { auto s = acquisition_preset("small", true, false); s.progress = false; return s; }());
    RglBrdf measured(src, "rgb.bsdf");
    compress::FitOptions fo;
    fo.preset = "tiny";
    fo.progress = false;
    fo.validation_pairs = 0;
    auto m = compress::fit_brdf(measured, fo).brdf;
    REQUIRE(m->band_kind() == BandKind::Rgb);
    MeasuredWriteOptions o = export_options(*m, "rgb.fbrdf", dir + "/rgb.bsdf", "small");
    o.progress = false;
    CHECK(o.rgb);
    write_measured(*m, dir + "/rgb.bsdf", o);
    RglTables t = read_rgl_tables(TensorFile(dir + "/rgb.bsdf"), {});
    CHECK(t.rgb);
    CHECK(test::node_error(RglBrdf(t, "x"), *m, t) < 2e-3);
  }
  SECTION("an RGL file re-exported keeps its parameterisation (its own NDF)") {
    test::TestGgx ggx;
    ggx.ax = 0.1f, ggx.ay = 0.25f;
    auto s = acquisition_preset("small", false, false);
    s.progress = false;
    write_rgl_file(dir + "/a.bsdf", acquire_rgl(ggx, s));
    BrdfPtr a = compress::load_material_file(dir + "/a.bsdf");
    MeasuredWriteOptions o = export_options(*a, "a.bsdf", dir + "/b.bsdf", "small");
    o.progress = false;
    write_measured(*a, dir + "/b.bsdf", o);
    RglTables ta = read_rgl_tables(TensorFile(dir + "/a.bsdf"), {}), tb = read_rgl_tables(TensorFile(dir + "/b.bsdf"), {});
    // θi from σ recomputed from the file's own NDF (to float rounding: 1e-4 rad is 0.006°)
    REQUIRE(ta.theta_i.size() == tb.theta_i.size());
    for (size_t k = 0; k < ta.theta_i.size(); ++k) CHECK(tb.theta_i[k] == Approx(ta.theta_i[k]).margin(1e-4));
    CHECK(ta.phi_i == tb.phi_i);
    CHECK(ta.wavelengths == tb.wavelengths);
    // the same incidences and the same NDF give the same nodes: the whole file within float
    // rounding of the ones it was made from (not only at the nodes)
    auto e = test::relative_error(RglBrdf(tb, "b"), *a, 5000, ta.wavelengths, 3, 0.17f);
    CHECK(e.p99 < 1e-3);
  }
  SECTION("isotropic: MERL equal at the bin centres (a spectral input's colour)") {
    BrdfPtr plastic = make_model("plastic", ModelParams::parse({"alpha=0.15", "albedo=0.4"}, "test"));
    compress::FitOptions fo;
    fo.preset = "tiny";
    fo.wavelengths = {450.f, 550.f, 650.f};
    fo.progress = false;
    fo.validation_pairs = 0;
    auto m = compress::fit_brdf(*plastic, fo).brdf;
    REQUIRE(m->isotropic());  // measured so (symmetry.h): no azimuth in D and G
    MeasuredWriteOptions o = export_options(*m, "p.fbrdf", dir + "/p.binary", "small");
    write_measured(*m, dir + "/p.binary", o);
    auto merl = MerlBrdf::load(dir + "/p.binary");
    const std::vector<float> nodes = rgb_node_wavelengths();
    std::vector<float> spectrum(nodes.size());
    double worst = 0;
    int checked = 0;
    for (size_t cell = 0; cell < MerlBrdf::kCells; cell += 997) {
      double th, td, pd;
      MerlBrdf::cell_center(cell, th, td, pd);
      Vec3 wi, wo;
      half_diff_to_dirs({float(th), 0.f, float(td), float(pd)}, wi, wo);
      if (!(wi.z > 0 && wo.z > 0)) continue;
      m->eval(wi, wo, nodes, spectrum);
      float rgb[3];
      rgb_from_spectrum(spectrum, rgb);
      for (int c = 0; c < 3; ++c) {
        // the file holds value / scale as a double: read back to a float's rounding
        const double want = std::max(0.f, rgb[c]);
        worst = std::max(worst, std::abs(merl->cell_value(c, cell) - want) / std::max(want, 1e-6));
      }
      ++checked;
    }
    CHECK(checked > 1000);
    CHECK(worst < 1e-6);
  }
  SECTION("MERL to MERL: values and no-data cells as they were") {
    BrdfPtr plastic = make_model("plastic", ModelParams::parse({"alpha=0.15"}, "test"));
    write_merl_from_model(*plastic, dir + "/h.binary", 80.f);
    BrdfPtr a = compress::load_material_file(dir + "/h.binary");
    MeasuredWriteOptions o = export_options(*a, "h.binary", dir + "/h2.binary", "small");
    write_measured(*a, dir + "/h2.binary", o);
    auto ma = MerlBrdf::load(dir + "/h.binary"), mb = MerlBrdf::load(dir + "/h2.binary");
    CHECK(ma->no_data_count() > 0);
    CHECK(mb->no_data_count() == ma->no_data_count());
    size_t differ = 0;
    for (size_t cell = 0; cell < MerlBrdf::kCells; ++cell)
      for (int c = 0; c < 3; ++c) differ += ma->cell_value(c, cell) != mb->cell_value(c, cell);
    CHECK(differ == 0);
  }
  SECTION("an anisotropic material is refused as MERL, saying why") {
    auto m = fitted_ggx("tiny", 0.15f, 0.3f);
    REQUIRE_FALSE(m->isotropic());
    CHECK_THROWS_WITH(export_options(*m, "g.fbrdf", dir + "/g.binary", "small"),
                      Catch::Contains("g.fbrdf") && Catch::Contains("anisotropic") && Catch::Contains("MERL") &&
                          Catch::Contains(".bsdf"));
    CHECK_THROWS_WITH(is_merl_output(dir + "/g.exr"), Catch::Contains("unknown output format '.exr'"));
  }
}
