// `facet measure` with the two stand-ins for measured materials (brdf/analytic/glossy.h,
// tilted_conductor.h): glossy to a MERL .binary, tilted_conductor to an RGL .bsdf at the small
// preset over the full 2π of φi (reduction 1), read back by `facet info` and `facet eval`
// (the file keeps the model's φ → φ + π asymmetry and glossy's sharpening toward grazing);
// a --reduction the tilted model lacks the symmetry for is refused and writes nothing.
#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>

#include "brdf/vec.h"
#include "facet_cli.h"
#include "support/test_paths.h"

using namespace facet;
using Catch::Contains;

namespace {

/// fr at the first band for each pair line printed by `facet eval` (comment lines skipped).
std::vector<double> first_values(const std::string& out) {
  std::vector<double> v;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#') v.push_back(std::stod(line));
  return v;
}

std::string pair_line(const Vec3& wi, const Vec3& wo) {
  std::ostringstream os;
  os.precision(9);
  os << wi.x << ' ' << wi.y << ' ' << wi.z << ' ' << wo.x << ' ' << wo.y << ' ' << wo.z << '\n';
  return os.str();
}

}  // namespace

TEST_CASE("facet measure: glossy to MERL, tilted_conductor to RGL over 2pi, read back", "[app]") {
  std::string dir = test::scratch_dir("cli_standins");
  auto r = test::run_facet({"measure", "--model", "glossy", "-o", "glossy.binary"}, dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("MERL isotropic RGB"));
  r = test::run_facet({"measure", "--model", "tilted_conductor", "--preset", "small", "-o", "tilted.bsdf"}, dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  r = test::run_facet({"info", "tilted.bsdf"}, dir);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Contains("anisotropic (reduction 1") && Contains("8 phi_i x 6 theta_i") &&
                        Contains("-180") && Contains(" 180") && Contains("tilted facets"));

  // tilted: wi at 30° on the +x side mirrors off the mean facet into the normal; rotated by π
  // about the normal the same pair reads ~120x less (the model's own ratio, 122x).
  Vec3 wi = spherical_direction(30 * kPi / 180, 0.f), n{0, 0, 1};
  test::write_bytes(dir + "/tilted.txt", pair_line(wi, n) + pair_line({-wi.x, -wi.y, wi.z}, n));
  r = test::run_facet({"eval", "tilted.bsdf", "tilted.txt"}, dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  auto v = first_values(r.out);
  REQUIRE(v.size() == 2);
  INFO("tilted.bsdf: " << v[0] << " vs " << v[1]);
  CHECK(v[0] > 10 * v[1]);

  // glossy: the mirror peak at 80° against normal incidence (MERL's θh bins are finest at the
  // peak): the model's growth by orders of magnitude survives the tabulation.
  Vec3 w80 = spherical_direction(80 * kPi / 180, 0.f);
  test::write_bytes(dir + "/glossy.txt", pair_line(n, n) + pair_line(w80, {-w80.x, -w80.y, w80.z}));
  r = test::run_facet({"eval", "glossy.binary", "glossy.txt"}, dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  v = first_values(r.out);
  REQUIRE(v.size() == 2);
  INFO("glossy.binary: " << v[0] << " -> " << v[1]);
  CHECK(v[1] > 100 * v[0]);
}

TEST_CASE("facet measure: a reduction the model lacks the symmetry for is refused", "[app]") {
  std::string dir = test::scratch_dir("cli_standins_reduction");
  for (const char* red : {"2", "4"}) {
    auto r = test::run_facet({"measure", "--model", "tilted_conductor", "--preset", "small", "--reduction", red,
                              "-o", "tilted.bsdf"},
                             dir);
    INFO(r.err);
    CHECK(r.status == 1);
    CHECK_THAT(r.err, Contains(std::string("reduction ") + red) && Contains("measure it with reduction 1"));
    CHECK(test::folder_entries(dir).empty());
  }
  // a model with the symmetry still takes one
  auto r = test::run_facet({"measure", "--model", "glossy", "--preset", "small", "--reduction", "4", "-o", "g.bsdf"}, dir);
  INFO(r.err);
  CHECK(r.status == 0);
}
