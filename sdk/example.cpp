// Example use of the standalone .fbrdf reader (sdk/fbrdf.h, format versions 1 to 4): load a file
// given on the command line and print what it holds, fr at a few direction pairs and
// wavelengths, and one importance sample with its pdf. Builds with nothing but the header:
//   g++ -std=c++17 -I sdk sdk/example.cpp -o fbrdf_example && ./fbrdf_example material.fbrdf
#include <cmath>
#include <cstdio>
#include <exception>

#include "fbrdf.h"

namespace {
fbrdf::Vec3 dir(float theta_deg, float phi_deg) {
  const float t = theta_deg * 3.14159265f / 180.f, p = phi_deg * 3.14159265f / 180.f;
  return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s FILE.fbrdf\n", argv[0]);
    return 2;
  }
  try {
    const fbrdf::Material m(argv[1]);
    std::printf("file %s: version %u, %d %s bands (%g-%g nm), %d lobe(s), %s, %s\n", argv[1], m.version(), m.bands(),
                m.kind() == fbrdf::Kind::Rgb ? "RGB" : "spectral", m.wavelengths().front(), m.wavelengths().back(),
                m.lobes(), m.two_sided() ? "two-sided" : "one-sided", m.half_precision() ? "f16" : "f32");
    std::printf("source: %s\n", m.source().c_str());
    const float lambda[4] = {450.f, 550.f, 600.f, 650.f};
    const float pairs[3][4] = {{30, 0, 30, 180}, {60, 90, 45, 200}, {85, 10, 80, 190}};  // θi, φi, θo, φo (deg)
    for (const auto& q : pairs) {
      float f[4];
      m.eval(dir(q[0], q[1]), dir(q[2], q[3]), lambda, f, 4);
      std::printf("fr(theta_i %g, phi_i %g; theta_o %g, phi_o %g) at 450/550/600/650 nm: %g %g %g %g\n", q[0], q[1],
                  q[2], q[3], f[0], f[1], f[2], f[3]);
    }
    const fbrdf::Vec3 wi = dir(40, 30);
    const fbrdf::Sample s = m.sample(wi, 0.7f, 0.3f);
    std::printf("sample(wi = theta 40, phi 30; u = 0.7, 0.3): wo = (%g, %g, %g), pdf %g, pdf(wi, wo) %g\n", s.wo.x,
                s.wo.y, s.wo.z, s.pdf, m.pdf(wi, s.wo));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
