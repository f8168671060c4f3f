// The bands a fit keeps (compress/band_selection.h): the fewest between which the data
// interpolate linearly in wavelength within the tolerance, and a fit of those measured at every
// band of its input.
#include <catch2/catch.hpp>

#include <filesystem>

#include "brdf/model_registry.h"
#include "compress/band_selection.h"
#include "compress/compress.h"
#include "compress/presets.h"
#include "support/test_paths.h"
#include "test_models.h"

using namespace facet;
using namespace facet::compress;

namespace {
std::vector<float> bands_every_10nm(float lo, float hi) {
  std::vector<float> l;
  for (float x = lo; x <= hi + 1e-3f; x += 10.f) l.push_back(x);
  return l;
}
Resampled resampled(const std::string& model, const std::vector<std::string>& params, const std::vector<float>& bands) {
  const BrdfPtr m = make_model(model, ModelParams::parse(params, "test"));
  return resample(*m, make_preset("default").grid, bands, false);
}
}  // namespace

TEST_CASE("a spectrum linear in wavelength between knots keeps exactly its ends and knots") {
  // A Lambertian surface is albedo/π, linear in the albedo, and the albedo is linear between
  // its knots: between two knots the interpolation is exact (to float rounding), across one it
  // is not. Bands every 10 nm from 400 to 700 nm, knots at 400, 550 and 700 nm (bands 0, 15, 30).
  const std::vector<float> l = bands_every_10nm(400, 700);
  REQUIRE(l.size() == 31);
  const Resampled tent = resampled("lambertian", {"albedo=0.1,0.8,0.2", "wavelengths=400,550,700"}, l);
  CHECK(interpolation_error(tent, 0, 7, 15) < 1e-6);
  CHECK(interpolation_error(tent, 15, 22, 30) < 1e-6);
  // Across the knot: band 15 (albedo 0.8) read from 0.1 and 0.2 is ln(1 + 0.15 cos/π) against
  // ln(1 + 0.8 cos/π): about 0.1 on average over the hemisphere, far above the tolerance.
  CHECK(interpolation_error(tent, 0, 15, 30) > 0.05);
  const std::vector<size_t> keep = select_fit_bands(tent, kBandTolerance);
  CHECK(keep == std::vector<size_t>{0, 15, 30});
  // A constant spectrum keeps its two ends; no tolerance keeps every band; so do RGB data and
  // two bands, which there is nothing to leave out of.
  const Resampled flat = resampled("lambertian", {"albedo=0.5"}, l);
  CHECK(select_fit_bands(flat, kBandTolerance) == std::vector<size_t>{0, 30});
  CHECK(select_fit_bands(tent, 0).size() == 31);
  Resampled rgb = tent;
  rgb.kind = BandKind::Rgb;
  CHECK(select_fit_bands(rgb, kBandTolerance).size() == 31);
  const Resampled two = resampled("lambertian", {"albedo=0.1,0.8", "wavelengths=400,700"}, {400.f, 700.f});
  CHECK(select_fit_bands(two, kBandTolerance).size() == 2);
}

TEST_CASE("every band left out of a curved spectrum interpolates within the tolerance, and the kept ones are needed") {
  // Gold's reflectance (tabulated n, k) bends through the visible: bands every 10 nm over
  // 360-830 nm, the Morpho scene's film range.
  const std::vector<float> l = bands_every_10nm(360, 830);
  const Resampled gold = resampled("ggx_conductor", {"metal=gold", "alpha=0.2"}, l);
  const double tol = kBandTolerance;
  const std::vector<size_t> keep = select_fit_bands(gold, tol);
  INFO(keep.size() << " of " << l.size() << " bands kept");
  REQUIRE(keep.front() == 0);
  REQUIRE(keep.back() == l.size() - 1);
  CHECK(keep.size() < l.size());  // some bands can go
  CHECK(keep.size() > 2);         // and not all: the spectrum is not one straight line
  for (size_t i = 0; i + 1 < keep.size(); ++i) {
    for (size_t c = keep[i] + 1; c < keep[i + 1]; ++c) CHECK(interpolation_error(gold, keep[i], c, keep[i + 1]) <= tol);
    // Greedy from the first band: the span to the next kept band but one does not hold.
    if (i + 2 < keep.size()) {
      double worst = 0;
      for (size_t c = keep[i] + 1; c < keep[i + 2]; ++c) worst = std::max(worst, interpolation_error(gold, keep[i], c, keep[i + 2]));
      CHECK(worst > tol);
    }
  }
}

TEST_CASE("a fit of the bands a red plastic needs is measured at all its bands, as good as the fit of every band, and smaller") {
  // The RGL acquisition of the red plastic (the database preset: 195 bands over 360-1000 nm).
  const std::string dir = test::scratch_dir("band_selection");
  const BrdfPtr file = test::red_plastic_file(dir);
  REQUIRE(file->bands().size() == 195);
  auto fit = [&](double band_tol) {
    FitOptions o;
    o.preset = "default";
    o.progress = false;
    o.validation_pairs = 8192;
    o.band_tol = band_tol;
    return fit_brdf(*file, o);
  };
  const FitResult some = fit(-1), all = fit(0);  // the preset's tolerance, and every band
  REQUIRE(make_preset("default").band_tol == kBandTolerance);
  CHECK(all.model.wavelengths.size() == 195);
  CHECK(some.report.input_bands == 195);
  // The albedo's four knots inside the range (450 to 640 nm; 380 and 800 lie beyond the data's
  // flat ends) and the two ends: its spectrum is linear between them, and the plastic's
  // reflectance nearly so (its base is seen through the coat's internal reflections).
  INFO("bands kept: " << some.model.wavelengths.size());
  CHECK(some.model.wavelengths.size() >= 6);
  CHECK(some.model.wavelengths.size() <= 12);
  CHECK(some.report.errors.per_band.size() == 195);  // measured at every band, the left-out ones too
  const double e_some = some.report.errors.overall.log_rmse, e_all = all.report.errors.overall.log_rmse;
  INFO("log-RMSE " << e_some << " (" << some.model.wavelengths.size() << " bands) against " << e_all << " (40)");
  // What interpolation adds is at most the tolerance (1e-3) in quadrature, 0.1 % of an error of
  // 0.03; the rest is which minimum the fits reach, and a difference under kLobeGain (5 %) is
  // one the fitter itself does not count as real (compress.cpp, choose_lobes).
  CHECK(e_some <= (1 + kLobeGain) * e_all);
  CHECK(some.report.output_bytes < all.report.output_bytes / 2);
  // The file holds the kept bands, and what it reads at a band left out is the interpolation
  // between the two around it.
  save_fit(some, dir + "/some.fbrdf");
  const BrdfPtr loaded = load_fbrdf(dir + "/some.fbrdf");
  REQUIRE(loaded->bands().size() == some.model.wavelengths.size());
  const Vec3 wi = normalize(Vec3{0.4f, 0.1f, 0.9f}), wo = normalize(Vec3{-0.4f, 0.f, 0.9f});
  const auto& w = some.model.wavelengths;
  const float lo = w[1], hi = w[2], mid = 0.5f * (lo + hi);
  float a = 0, b = 0, m = 0;
  loaded->eval(wi, wo, std::span<const float>(&lo, 1), std::span<float>(&a, 1));
  loaded->eval(wi, wo, std::span<const float>(&hi, 1), std::span<float>(&b, 1));
  loaded->eval(wi, wo, std::span<const float>(&mid, 1), std::span<float>(&m, 1));
  CHECK(m == Approx(0.5 * (a + b)).epsilon(1e-5));
}
