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

}  // namespace facet::render
