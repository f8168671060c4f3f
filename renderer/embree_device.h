// The one owner of everything Embree 3 creates (REFERENCES.md §8, after the Embree "minimal"
// tutorial and Mitsuba's scene_embree.inl): a device whose error callback turns Embree errors
// into facet::Error (raised on the calling thread at the next check), triangle geometries made
// from TriangleMesh, one committed scene, and single-ray queries with every ray field set.
// Destruction releases the scene and device.
#pragma once

#include <embree3/rtcore.h>

#include <atomic>
#include <cstdint>
#include <limits>
#include <mutex>
#include <string>

#include "brdf/vec.h"
#include "renderer/geometry/mesh.h"

namespace facet::render {

struct RayHit {
  bool hit = false;
  float t = 0, u = 0, v = 0;
  uint32_t geom_id = 0, prim_id = 0;
  Vec3 ng;  ///< geometric normal, unnormalised: (p1 − p0) × (p2 − p0)
};

class EmbreeScene {
 public:
  EmbreeScene();
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  /// Add a mesh (its buffers are copied into Embree); returns its geometry id (0, 1, ...).
  uint32_t add_mesh(const TriangleMesh& mesh);
  /// Build the BVH; no more meshes afterwards.
  void commit();

  /// Closest hit along o + t·d, t ∈ (tnear, tfar).
  RayHit intersect(const Vec3& o, const Vec3& d, float tnear = 0.f,
                   float tfar = std::numeric_limits<float>::infinity()) const;
  /// True if anything blocks o + t·d for t ∈ (tnear, tfar).
  bool occluded(const Vec3& o, const Vec3& d, float tnear, float tfar) const;

  /// The committed scene, for callers that issue Embree queries themselves (bench_render).
  RTCScene handle() const { return scene_; }

  /// Throw facet::Error if Embree reported an error since the last check.
  void check() const;

 private:
  static void error_callback(void* user, RTCError code, const char* message);
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  bool committed_ = false;
  uint32_t geometries_ = 0;
  mutable std::mutex error_mutex_;
  mutable std::string error_;
  mutable std::atomic<bool> has_error_{false};
};

// The queries are inline: the path tracer issues one or two per vertex.
inline RayHit EmbreeScene::intersect(const Vec3& o, const Vec3& d, float tnear, float tfar) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = o.x;
  rh.ray.org_y = o.y;
  rh.ray.org_z = o.z;
  rh.ray.dir_x = d.x;
  rh.ray.dir_y = d.y;
  rh.ray.dir_z = d.z;
  rh.ray.tnear = tnear;
  rh.ray.tfar = tfar;
  rh.ray.time = 0.f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  // Embree reads only geomID and instID of the hit (Ng, u, v, primID are written on a hit).
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &ctx, &rh);
  RayHit r;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return r;
  r.hit = true;
  r.t = rh.ray.tfar;
  r.u = rh.hit.u;
  r.v = rh.hit.v;
  r.geom_id = rh.hit.geomID;
  r.prim_id = rh.hit.primID;
  r.ng = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
  return r;
}

inline bool EmbreeScene::occluded(const Vec3& o, const Vec3& d, float tnear, float tfar) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay ray;
  ray.org_x = o.x;
  ray.org_y = o.y;
  ray.org_z = o.z;
  ray.dir_x = d.x;
  ray.dir_y = d.y;
  ray.dir_z = d.z;
  ray.tnear = tnear;
  ray.tfar = tfar;
  ray.time = 0.f;
  ray.mask = 0xFFFFFFFFu;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(scene_, &ctx, &ray);
  return ray.tfar < 0.f;  // Embree sets tfar = −∞ on a hit
}

}  // namespace facet::render
