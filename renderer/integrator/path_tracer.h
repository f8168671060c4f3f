// Unidirectional spectral path tracing with next-event estimation and multiple importance
// sampling (power heuristic, Veach 1997) for every material and light, Russian roulette and
// a maximum depth. One path carries four hero wavelengths (REFERENCES.md §6); the BRDF
// interface's sampling density does not depend on λ, so the four share every direction.
// Shading frames come from the shape's shading normal and tangent; one-sided materials are
// black from behind, two-sided ones (Brdf::two_sided) are mirrored to the front. Every
// material, diffuse included, is reached only through the Brdf interface (eval at the four
// wavelengths at once, sample, pdf).
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/integrator/rng.h"
#include "renderer/scene/scene.h"
#include "renderer/spectrum/wavelengths.h"

namespace facet::render {

/// What one camera path returns: radiance at the four wavelengths and first-hit data.
struct PathSample {
  SampledSpectrum radiance{};
  bool hit_object = false;   ///< the camera ray hit a shape (not the background)
  int first_material = -1;   ///< material index of the camera ray's hit (−1: none / emitter)
  float cos_view = 0;        ///< |cos| between the view direction and the shading normal
  float cos_light = 0;       ///< |cos| of the first NEE direction to the shading normal
  bool has_cos_light = false;
  uint32_t rays = 0;         ///< rays traced (closest-hit and shadow)
};

/// One ray as the path tracer hands it to Embree (bench_render replays them through bare
/// Embree calls): closest-hit (rtcIntersect1, t ∈ (0, ∞)) or shadow (rtcOccluded1, t ∈ (0, tfar)).
struct TracedRay {
  Vec3 o, d;
  float tfar;
  bool shadow;
};

/// Which estimators of emitted light a path adds. Renders use both, weighted by MIS; each alone
/// is an unbiased estimator of the same image (light sampling covers every light, BRDF
/// sampling every direction), which is what tests/renderer/test_mis.cpp checks per light type:
/// that the MIS weights of the two strategies sum to one.
enum class LightEstimators {
  mis,          ///< next-event estimation and BRDF-sampled hits of lights, power heuristic
  light_only,   ///< next-event estimation alone, weight 1; BRDF-sampled hits of lights add nothing
  brdf_only,    ///< BRDF-sampled hits of lights alone, weight 1; no shadow rays
};

class PathTracer {
 public:
  explicit PathTracer(const Scene& scene, LightEstimators estimators = LightEstimators::mis);
  PathSample trace(const Vec3& origin, const Vec3& dir, const SampledSpectrum& lambda, Pcg32& rng) const;
  /// Append every ray traced from now on to `log` (nullptr: stop). For one thread only: the
  /// log is not synchronised.
  void set_ray_log(std::vector<TracedRay>* log) { log_ = log; }

 private:
  struct LightChoice {
    int area = -1;      ///< index into scene.area_lights, or −1 for the environment
    float prob = 0;
  };
  LightChoice choose_light(float u) const;
  float light_probability(int area_index) const;  ///< −1: environment

  const Scene& scene_;
  LightEstimators estimators_;
  int num_lights_ = 0;
  std::vector<TracedRay>* log_ = nullptr;
};

}  // namespace facet::render
