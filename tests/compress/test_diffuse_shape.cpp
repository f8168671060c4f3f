// The diffuse shape ρd·Q(θi)·Q(θo) (compress/factored_model.h) in the .fbrdf file: written as
// version 6 and read back (f32 exactly, f16 to its rounding), a model without it still written
// as version 5 or 4, and a shape of the wrong size, negative or not finite refused by facet's
// reader and by sdk/fbrdf.h, naming the file and the field. The fit of the shape:
// tests/compress/test_fitter.cpp (recovery, E monotone) and test_glossy_fit.cpp (the glossy
// stand-in's base at grazing).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "sdk/fbrdf.h"
#include "compress/fbrdf_file.h"
#include "compress/presets.h"
#include "compress/symmetry.h"
#include "support/fbrdf_bytes.h"
#include "support/test_paths.h"

using namespace facet;
using namespace facet::compress;

namespace {
// One isotropic lobe over a base that dims toward grazing, two bands.
FactoredModel shaped_model() {
  FactoredModel m;
  m.grid = isotropic_grid(make_grid(16, 8, 16, 8, 12, true));
  m.wavelengths = {450.f, 650.f};
  for (int b = 0; b < 2; ++b) {
    BandTables t;
    t.rho_d = 0.1f + 0.05f * b;
    t.rho_s = 0.5f;
    for (int i = 0; i < m.grid.theta_h.n; ++i) t.D.push_back(float(std::exp(-8 * m.grid.theta_h.node(i))));
    for (int i = 0; i < m.grid.theta_d.n; ++i) t.F.push_back(1.f + 0.1f * i);
    for (int i = 0; i < m.grid.g.n; ++i) {
      t.G.push_back(i + 1 == m.grid.g.n ? 0.f : float(std::cos(m.grid.g.node(i))));
      t.Q.push_back(float(1.0 - (0.6 + 0.2 * b) * std::pow(m.grid.g.node(i) / (kPiD / 2), 2)));
    }
    m.bands.push_back(t);
  }
  return m;
}
}  // namespace

TEST_CASE("diffuse shape: written as version 6 and read back, version 4 without it, bad shapes refused") {
  const std::string dir = test::scratch_dir("diffuse_shape_file");
  const FactoredModel m = shaped_model();
  const std::string f6 = dir + "/q.fbrdf", f16 = dir + "/q16.fbrdf", f4 = dir + "/plain.fbrdf";
  write_fbrdf(f6, m, Precision::F32, nullptr, "{}");
  write_fbrdf(f16, m, Precision::F16, nullptr, "{}");
  FbrdfContents c = read_fbrdf(f6);
  CHECK(c.version == 6);
  for (size_t b = 0; b < 2; ++b) CHECK(c.model.bands[b].Q == m.bands[b].Q);
  FbrdfContents h = read_fbrdf(f16);
  for (size_t b = 0; b < 2; ++b)
    for (size_t i = 0; i < m.bands[b].Q.size(); ++i)  // f16: a relative step of 2^-11 of the scale
      CHECK(h.model.bands[b].Q[i] == Approx(m.bands[b].Q[i]).margin(1.0 / 2048));
  FactoredModel plain = m;
  for (auto& t : plain.bands) t.Q.clear();
  write_fbrdf(f4, plain, Precision::F32, nullptr, "{}");
  CHECK(read_fbrdf(f4).version == 4);
  // Version 6 adds the narrowing count (0 here), the shape's node count and 2 bands of Q.
  CHECK(std::filesystem::file_size(f6) == std::filesystem::file_size(f4) + 4 + 4 + 2 * 4 * size_t(m.grid.g.n));
  CHECK(fbrdf_size(m, Precision::F32, nullptr, "{}") == std::filesystem::file_size(f6));
  // facet's model and the standalone header read the shape alike.
  fbrdf::Material sdk(f6);
  CHECK(sdk.version() == 6u);
  FactoredBrdf model(c.model);
  const Vec3 wi{0.9f, 0.f, 0.43589f}, wo{0.f, 0.8f, 0.6f};  // off the mirror: the base shows
  float mine[2];
  model.eval_bands(wi, wo, mine);
  CHECK(sdk.eval({wi.x, wi.y, wi.z}, {wo.x, wo.y, wo.z}, 450.f) == mine[0]);
  // The shape sits after the axes (24 + 7·16), the narrowing count (version 6: 0), the two
  // texts ("" and "{}") and wavelengths, ρd and clamps (12 bytes per band).
  const std::vector<char> bytes = test::file_bytes(f6);
  auto rewrite = [&](size_t at, const void* v, const std::string& name) {
    return test::write_patched_fbrdf(bytes, at, v, dir + "/" + name);
  };
  const size_t shape = 24 + 7 * 16 + 4 + 4 + (4 + 2) + 12 * 2;
  uint32_t count;
  std::memcpy(&count, bytes.data() + shape, 4);
  REQUIRE(count == uint32_t(m.grid.g.n));
  const uint32_t wrong = 5;
  const float negative = -0.5f, nan = std::nanf("");
  const std::string a = rewrite(shape, &wrong, "count.fbrdf"), b = rewrite(shape + 8, &negative, "negative.fbrdf"),
                    n = rewrite(shape + 12, &nan, "nan.fbrdf");
  CHECK_THROWS_WITH(read_fbrdf(a), Catch::Contains(a) && Catch::Contains("diffuse shape has 5 nodes"));
  CHECK_THROWS_WITH(read_fbrdf(b), Catch::Contains(b) && Catch::Contains("table Q"));
  CHECK_THROWS_WITH(read_fbrdf(n), Catch::Contains(n) && Catch::Contains("band 0 Q"));
  CHECK_THROWS_WITH(fbrdf::Material(a), Catch::Contains(a) && Catch::Contains("diffuse shape has 5 nodes"));
  CHECK_THROWS_WITH(fbrdf::Material(b), Catch::Contains(b) && Catch::Contains("table Q"));
  CHECK_THROWS_WITH(fbrdf::Material(n), Catch::Contains(n) && Catch::Contains("band 0 Q"));
  // A model whose bands disagree (one with a shape, one without) is not written.
  FactoredModel mixed = m;
  mixed.bands[1].Q.clear();
  CHECK_THROWS_WITH(write_fbrdf(dir + "/mixed.fbrdf", mixed, Precision::F32, nullptr, "{}"), Catch::Contains("table Q"));
}
