// Path tracing with NEE and MIS (see path_tracer.h).
#include "renderer/integrator/path_tracer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "brdf/sampling.h"

namespace facet::render {
namespace {

// Offset a ray origin off the surface along the geometric normal (on the side of `dir`),
// scaled with the magnitude of the position so that float error never re-hits the surface.
Vec3 offset_origin(const Vec3& p, const Vec3& ng, const Vec3& dir) {
  float scale = 1e-4f * (1.f + std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}));
  return p + (dot(ng, dir) >= 0 ? ng : -ng) * scale;
}

bool is_black(const SampledSpectrum& s) {
  for (float v : s)
    if (v != 0.f) return false;
  return true;
}

}  // namespace

PathTracer::PathTracer(const Scene& scene, LightEstimators estimators) : scene_(scene), estimators_(estimators) {
  num_lights_ = int(scene.area_lights.size()) + (scene.environment ? 1 : 0);
}

// Lights are chosen uniformly: simple, and exact for the densities MIS needs.
PathTracer::LightChoice PathTracer::choose_light(float u) const {
  LightChoice c;
  if (num_lights_ == 0) return c;
  int i = std::min(num_lights_ - 1, int(u * num_lights_));
  c.area = i < int(scene_.area_lights.size()) ? i : -1;
  c.prob = 1.f / num_lights_;
  return c;
}

float PathTracer::light_probability(int) const { return num_lights_ > 0 ? 1.f / num_lights_ : 0.f; }

PathSample PathTracer::trace(const Vec3& origin, const Vec3& direction, const SampledSpectrum& lambda,
                             Pcg32& rng) const {
  PathSample out;
  SampledSpectrum beta;
  beta.fill(1.f);
  SampledSpectrum tmp, f;
  Vec3 o = origin, d = direction;
  float prev_pdf = 0.f;  // solid-angle density of the BRDF sample that made this ray
  const auto& settings = scene_.integrator;
  // Light found by a BRDF-sampled ray (after the camera ray) and by next-event estimation: how
  // much of each a path adds (MIS weights, or one strategy alone: LightEstimators).
  const bool use_brdf_hits = estimators_ != LightEstimators::light_only;
  const bool use_nee = estimators_ != LightEstimators::brdf_only;
  const bool mis = estimators_ == LightEstimators::mis;
  EnvSpectra env_spectra;
  if (scene_.environment) scene_.environment->bind(lambda, env_spectra);

  for (int depth = 0;; ++depth) {
    if (log_) log_->push_back({o, d, std::numeric_limits<float>::infinity(), false});
    RayHit hit = scene_.embree->intersect(o, d);
    ++out.rays;
    if (!hit.hit) {
      if (scene_.environment && (depth == 0 || use_brdf_hits)) {
        float w = 1.f;
        if (depth == 0 || !mis) {
          scene_.environment->eval(d, env_spectra, tmp);
        } else {
          float pdf_env = scene_.environment->eval_pdf(d, env_spectra, tmp);
          w = power_heuristic(prev_pdf, light_probability(-1) * pdf_env);
        }
        for (int k = 0; k < kWavelengths; ++k) out.radiance[k] += beta[k] * tmp[k] * w;
      }
      break;
    }
    const Shape& shape = scene_.shapes[hit.geom_id];
    SurfacePoint sp = surface_point_at_hit(shape.mesh, hit.prim_id, hit.u, hit.v, shape.tangent, o + d * hit.t, hit.ng);
    Vec3 wi_world = -d;
    if (depth == 0) {
      out.hit_object = true;
      out.first_material = shape.material;
      out.cos_view = std::abs(dot(wi_world, sp.frame.n));
    }
    if (shape.light >= 0 && (depth == 0 || use_brdf_hits)) {
      const AreaLight& light = scene_.area_lights[shape.light];
      light.eval(sp.ng, wi_world, lambda, tmp);
      float w = 1.f;
      if (depth > 0 && mis) {
        float cos_l = std::abs(dot(sp.ng, wi_world));
        float pdf_light = cos_l > 0 ? light_probability(shape.light) * light.pdf_area() * hit.t * hit.t / cos_l : 0.f;
        w = power_heuristic(prev_pdf, pdf_light);
      }
      for (int k = 0; k < kWavelengths; ++k) out.radiance[k] += beta[k] * tmp[k] * w;
    }
    if (shape.material < 0 || depth >= settings.max_depth) break;
    const Brdf& brdf = *scene_.materials[shape.material].brdf;

    // Shading frame on the camera side; the geometric normal on the same side as wi.
    Frame frame = sp.frame;
    Vec3 wi = frame.to_local(wi_world);
    if (wi.z <= 0.f) {
      if (!brdf.two_sided()) break;
      frame.n = -frame.n;
      frame.t = -frame.t;
      wi = frame.to_local(wi_world);
      if (wi.z <= 0.f) break;
    }
    Vec3 ng = dot(sp.ng, wi_world) >= 0 ? sp.ng : -sp.ng;

    // Next-event estimation.
    if (num_lights_ > 0 && use_nee) {
      LightChoice lc = choose_light(rng.uniform());
      float u_tri = rng.uniform();
      Vec2 u = rng.uniform2();
      Vec3 wl, light_p, light_n;
      float dist = std::numeric_limits<float>::infinity(), pdf_light = 0.f;
      SampledSpectrum le{};
      if (lc.area >= 0) {
        const AreaLight& light = scene_.area_lights[lc.area];
        AreaLightSample ls = light.sample(u_tri, u);
        light_p = ls.p;
        light_n = ls.n;
        Vec3 to = ls.p - sp.p;
        float d2 = dot(to, to);
        if (d2 > 0) {
          dist = std::sqrt(d2);
          wl = to / dist;
          float cos_l = std::abs(dot(ls.n, wl));
          if (cos_l > 0) {
            pdf_light = lc.prob * ls.pdf_area * d2 / cos_l;
            light.eval(ls.n, -wl, lambda, le);
          }
        }
      } else {
        EnvRandom eu;
        eu.row_bits = rng.next();
        eu.col_bits = rng.next();
        eu.row_coin = rng.uniform();
        eu.col_coin = rng.uniform();
        eu.pos = u;
        EnvSample es = scene_.environment->sample_eval(eu, env_spectra, le);
        if (es.pdf > 0) {
          wl = es.dir;
          pdf_light = lc.prob * es.pdf;
        }
      }
      if (pdf_light > 0 && std::isfinite(pdf_light)) {
        Vec3 wo = frame.to_local(wl);
        if (depth == 0 && wo.z > 0) {
          out.cos_light = wo.z;
          out.has_cos_light = true;
        }
        if (wo.z > 0 && dot(wl, ng) > 0 && !is_black(le)) {
          // MIS needs the BRDF's density of wo too: one call for both.
          float brdf_pdf = mis ? brdf.eval_pdf(wi, wo, lambda, f) : (brdf.eval(wi, wo, lambda, f), 0.f);
          if (!is_black(f)) {
            // The shadow ray runs between the two offset points: from the surface point moved
            // off its surface, to the light point moved off the light towards it. (Its
            // direction and length taken from the unmoved points let it overshoot the light's
            // plane by the offset and hit the light itself: ground far from a small area light,
            // where the ray is nearly parallel to that plane, went black.)
            Vec3 po = offset_origin(sp.p, ng, wl);
            Vec3 dir = wl;
            float tfar = dist;
            if (!std::isinf(dist)) {
              Vec3 to = offset_origin(light_p, light_n, -wl) - po;
              tfar = std::sqrt(dot(to, to));
              dir = to / tfar;
              tfar *= 1.f - 1e-4f;
            }
            ++out.rays;
            if (log_) log_->push_back({po, dir, tfar, true});
            if (tfar > 0 && !scene_.embree->occluded(po, dir, 0.f, tfar)) {
              float w = mis ? power_heuristic(pdf_light, brdf_pdf) : 1.f;
              float c = wo.z * w / pdf_light;
              for (int k = 0; k < kWavelengths; ++k) out.radiance[k] += beta[k] * f[k] * le[k] * c;
            }
          }
        }
      }
    }

    // Continue the path by sampling the BRDF.
    BrdfSample bs = brdf.sample_eval(wi, rng.uniform2(), lambda, f);
    if (!(bs.pdf > 0) || !std::isfinite(bs.pdf) || bs.wo.z <= 0) break;
    Vec3 wo_world = frame.to_world(bs.wo);
    if (dot(wo_world, ng) <= 0) break;  // below the geometric surface: shading-normal leak
    float c = bs.wo.z / bs.pdf;
    float max_beta = 0.f;
    for (int k = 0; k < kWavelengths; ++k) {
      beta[k] *= f[k] * c;
      max_beta = std::max(max_beta, beta[k]);
    }
    if (!(max_beta > 0)) break;
    if (depth + 1 >= settings.rr_depth) {
      float survive = std::min(1.f, max_beta);
      if (rng.uniform() >= survive) break;
      for (float& b : beta) b /= survive;
    }
    prev_pdf = bs.pdf;
    o = offset_origin(sp.p, ng, wo_world);
    d = wo_world;
  }
  return out;
}

}  // namespace facet::render
