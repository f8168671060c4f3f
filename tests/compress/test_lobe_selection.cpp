// The lobe count chosen per isotropic input (compress.cpp: choose_lobes, Preset::
// select_isotropic_lobes): the fit tries 1 .. the preset's isotropic lobes and keeps the count
// with the lowest log-RMSE on selection pairs drawn apart from the validation pairs. Asserted on
// two stand-ins where a fixed count is wrong one way or the other (measured at `default`, 450 /
// 550 / 650 nm, validation log-RMSE): a rough copper, where further lobes gain little (three
// read 0.0046 against one's 0.0049, which the selection keeps: two gain under 5 %; before
// fitter version 10, whose further lobes' F floor is in fitter.h, three overshot near grazing
// and read 0.063), and a rough plastic (α = 0.3), which one lobe cannot hold (0.0078 on the
// selection pairs, three 0.0026).
#include <catch2/catch.hpp>

#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "compress/compress.h"
#include "compress/metrics.h"
#include "compress/presets.h"

using namespace facet;
using namespace facet::compress;

namespace {
// per_band: F, G and Q per band, no spectral bases for them (the default on isotropic data holds
// them by bases of rank <= 4, which on three bands also tie the further lobes' F across the bands:
// three lobes of the rough copper then read 0.0050 like one, no longer overshooting).
FitResult fit_default(const Brdf& model, int lobes, bool per_band = false) {
  FitOptions o;
  if (per_band) o.f_max_rank = o.q_max_rank = 0;
  o.progress = false;
  o.wavelengths = {450.f, 550.f, 650.f};
  o.validation_pairs = 8192;
  o.lobes = lobes;  // 0: the preset's, chosen
  return fit_brdf(model, o);
}
}  // namespace

TEST_CASE("isotropic fits choose their lobe count on selection pairs: fewer where more overshoot, more where one cannot hold a coat over its base") {
  const int most = make_preset("default").isotropic_lobes;
  REQUIRE(most >= 3);
  SECTION("rough copper: further lobes gain under the selection's threshold, fewer are kept") {
    BrdfPtr copper = make_model("beckmann_conductor", ModelParams::parse({"metal=copper", "alpha=0.3"}, "test"));
    FitResult chosen = fit_default(*copper, 0, true), three = fit_default(*copper, 3, true);
    INFO("chosen " << chosen.model.lobes() << " lobes: log-rmse " << chosen.report.errors.overall.log_rmse
                   << ", three: " << three.report.errors.overall.log_rmse);
    const auto& e = chosen.report.lobe_selection;
    const size_t k = chosen.model.lobes();
    CHECK(three.report.lobe_selection.empty());  // a count asked for is not selected
    CHECK(k < 3);
    // On the validation pairs (which the selection never saw) the count kept gives up at most
    // what it declined: each further lobe gained under kLobeGain on the selection pairs, so
    // three lobes read no lower than (1 − kLobeGain)² of it, up to the two pair sets' sampling
    // (measured: one lobe 0.0049, three 0.0046).
    CHECK(chosen.report.errors.overall.log_rmse * (1 - kLobeGain) * (1 - kLobeGain) < three.report.errors.overall.log_rmse);
    // The selection's record: the counts tried, up to the first that did not pay (or the most);
    // the one kept is the lowest of them but for kLobeGain, and each count kept paid its gain.
    REQUIRE(e.size() >= k);
    REQUIRE(e.size() <= size_t(most));
    CHECK(e[k - 1] <= *std::min_element(e.begin(), e.end()) / (1 - kLobeGain) + 1e-12);
    for (size_t j = 1; j < k; ++j) CHECK(e[j] < e[j - 1] * (1 - kLobeGain));
    if (e.size() > k) CHECK(e[k] >= e[k - 1] * (1 - kLobeGain));
  }
  SECTION("rough plastic: one lobe cannot hold the coat over its base, the chosen count does") {
    BrdfPtr plastic = make_model("plastic", ModelParams::parse({"alpha=0.3"}, "test"));
    FitResult chosen = fit_default(*plastic, 0), one = fit_default(*plastic, 1);
    INFO("chosen " << chosen.model.lobes() << " lobes: log-rmse " << chosen.report.errors.overall.log_rmse
                   << ", one: " << one.report.errors.overall.log_rmse);
    CHECK(chosen.model.lobes() >= 2);
    CHECK(chosen.report.errors.overall.log_rmse < 0.6 * one.report.errors.overall.log_rmse);
    // On the selection pairs too, against the one-lobe candidate (given lobe 0's sweeps).
    const auto& e = chosen.report.lobe_selection;
    REQUIRE(e.size() >= chosen.model.lobes());
    CHECK(e[chosen.model.lobes() - 1] < 0.6 * e[0]);
  }
  SECTION("the selection pairs are not the validation pairs") {
    BrdfPtr copper = make_model("beckmann_conductor", ModelParams::parse({"metal=copper", "alpha=0.3"}, "test"));
    CHECK(selection_seed(*copper) != validation_seed(*copper));
    ValidationSet a = make_validation_set(*copper, 64, validation_seed(*copper)),
                  b = make_validation_set(*copper, 64, selection_seed(*copper));
    int same = 0;
    for (size_t i = 0; i < a.size(); ++i) same += a.wi[i].x == b.wi[i].x && a.wo[i].x == b.wo[i].x;
    CHECK(same < 4);
  }
}
