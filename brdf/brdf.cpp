// Default implementations of the BRDF interface (see brdf.h).
#include "brdf/brdf.h"

namespace facet {

void Brdf::eval_bands(const Vec3& wi, const Vec3& wo, std::span<float> out) const {
  eval(wi, wo, bands(), out);
}

float eval_at(const Brdf& brdf, const Vec3& wi, const Vec3& wo, float lambda) {
  float out = 0;
  brdf.eval(wi, wo, std::span<const float>(&lambda, 1), std::span<float>(&out, 1));
  return out;
}

}  // namespace facet
