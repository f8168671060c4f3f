// Fuzz target: RGL tensor files (brdf/rgl/tensor_file.h) and the RGL BRDF built from one
// (brdf/rgl/rgl_brdf.h), plain, a spectral pack (brdf/rgl/spectral_pack.h) or a corrected fit
// (compress/corrected_fit.h): parse, copy every field out, load, then evaluate and sample a few
// directions of what loaded.
#include <algorithm>
#include <vector>

#include "brdf/rgl/rgl_brdf.h"
#include "brdf/rgl/tensor_file.h"
#include "brdf/util/error.h"
#include "compress/corrected_fit.h"
#include "fuzz/fuzz_util.h"
#include "fuzz/targets.h"

namespace facet::fuzz {

namespace {
void exercise(const Brdf& b) {
  const Vec3 dirs[] = {{0.f, 0.f, 1.f}, {0.6f, 0.f, 0.8f}, {0.f, -0.96f, 0.28f}, {0.3f, 0.4f, -0.866f}};
  std::vector<float> lambda = {400.f, 550.f, 700.f}, out(3);
  std::vector<float> bands(b.bands().size());
  for (const Vec3& wi : dirs)
    for (const Vec3& wo : dirs) {
      b.eval(wi, wo, lambda, out);
      if (!bands.empty()) b.eval_bands(wi, wo, bands);
      b.pdf(wi, wo);
    }
  for (const Vec3& wi : dirs) b.sample(wi, {0.3f, 0.7f});
  (void)b.describe();
}
}  // namespace

int fuzz_rgl(const uint8_t* data, size_t size) {
  const std::string path = write_input("input.bsdf", data, size);
  try {
    TensorFile tf(path);
    std::vector<double> buf;
    for (const auto& f : tf.fields()) {
      uint64_t n = std::min<uint64_t>(f.count(), 256);
      buf.resize(n);
      tf.copy_to(f, 0, n, buf.data());
      if (f.count() > n) tf.copy_to(f, f.count() - 1, 1, buf.data());
    }
  } catch (const Error&) {
    return 0;
  }
  try {
    (void)describe_rgl(path);
    BrdfPtr b = load_rgl(path, LoadOptions{});
    exercise(*b);
    LoadOptions narrow;
    narrow.lambda_min = 500.f;
    narrow.lambda_max = 600.f;
    exercise(*load_rgl(path, narrow));
  } catch (const Error&) {
  }
  try {
    if (!compress::is_corrected_fit(path)) return 0;
    (void)compress::describe_corrected_fit(path);
    exercise(*compress::load_corrected_fit(path));
    LoadOptions narrow;
    narrow.lambda_min = 500.f;
    narrow.lambda_max = 600.f;
    exercise(*compress::load_corrected_fit(path, narrow));
  } catch (const Error&) {
  }
  return 0;
}

}  // namespace facet::fuzz
