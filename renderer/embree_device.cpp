// Embree device, scene and ray queries (see embree_device.h).
#include "renderer/embree_device.h"

#include <cstring>

#include "brdf/util/error.h"

namespace facet::render {

void EmbreeScene::error_callback(void* user, RTCError code, const char* message) {
  auto* self = static_cast<EmbreeScene*>(user);
  std::lock_guard<std::mutex> lock(self->error_mutex_);
  if (self->error_.empty()) self->error_ = str("Embree error ", int(code), ": ", message ? message : "(no message)");
  self->has_error_ = true;
}

EmbreeScene::EmbreeScene() {
  device_ = rtcNewDevice(nullptr);
  if (!device_) fail("Embree: cannot create a device (error ", int(rtcGetDeviceError(nullptr)), ")");
  rtcSetDeviceErrorFunction(device_, &EmbreeScene::error_callback, this);
  scene_ = rtcNewScene(device_);
  if (!scene_ || has_error_) {
    std::string message = has_error_ ? error_ : "cannot create a scene";
    if (scene_) rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);  // the destructor does not run for a throwing constructor
    fail("Embree: ", message);
  }
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
}

EmbreeScene::~EmbreeScene() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

void EmbreeScene::check() const {
  if (!has_error_) return;
  std::lock_guard<std::mutex> lock(error_mutex_);
  fail(error_);
}

uint32_t EmbreeScene::add_mesh(const TriangleMesh& mesh) {
  if (committed_) fail("EmbreeScene: add_mesh after commit");
  if (mesh.triangle_count() == 0) fail("EmbreeScene: empty mesh");
  RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  check();
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), mesh.positions.size()));
  auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(uint32_t), mesh.triangle_count()));
  if (!v || !idx) {
    rtcReleaseGeometry(geom);
    check();
    fail("Embree: cannot allocate geometry buffers");
  }
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    v[3 * i] = mesh.positions[i].x;
    v[3 * i + 1] = mesh.positions[i].y;
    v[3 * i + 2] = mesh.positions[i].z;
  }
  std::memcpy(idx, mesh.indices.data(), mesh.indices.size() * sizeof(uint32_t));
  rtcCommitGeometry(geom);
  uint32_t id = rtcAttachGeometry(scene_, geom);
  rtcReleaseGeometry(geom);  // the scene holds the reference now
  check();
  if (id != geometries_) fail("Embree: unexpected geometry id ", id);
  ++geometries_;
  return id;
}

void EmbreeScene::commit() {
  rtcCommitScene(scene_);
  committed_ = true;
  check();
}

}  // namespace facet::render
