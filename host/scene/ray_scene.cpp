#include "host/scene/ray_scene.h"

#include "host/support/parallel.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sss {
namespace {

void check_device(RTCDevice device, const char* step) {
  const RTCError error = rtcGetDeviceError(device);
  if (error != RTC_ERROR_NONE) throw std::runtime_error(std::string("Embree error ") + std::to_string(error) + " in " + step);
}

RTCRay make_ray(glm::vec3 origin, glm::vec3 direction, float tnear, float tfar) {
  RTCRay ray{};
  ray.org_x = origin.x, ray.org_y = origin.y, ray.org_z = origin.z;
  ray.dir_x = direction.x, ray.dir_y = direction.y, ray.dir_z = direction.z;
  ray.tnear = tnear;
  ray.tfar = tfar;
  ray.mask = 0xFFFFFFFFu;
  return ray;
}

}  // namespace

RayScene::RayScene(const Mesh& mesh) : mesh_(mesh) {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw std::runtime_error("Embree: cannot create a device");
  scene_ = rtcNewScene(device_);
  RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), mesh.positions.size()));
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned), mesh.triangles.size()));
  check_device(device_, "buffer allocation");
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    for (int k = 0; k < 3; ++k) vertices[3 * i + k] = mesh.positions[i][k];
    lo = glm::min(lo, mesh.positions[i]);
    hi = glm::max(hi, mesh.positions[i]);
  }
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) indices[3 * t + k] = mesh.triangles[t][k];
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(scene_, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(scene_);
  check_device(device_, "BVH build");
  // Offset against self-intersection, relative to the object's size so it is scale invariant.
  offset_ = 1e-4f * std::max(glm::length(hi - lo), std::numeric_limits<float>::min());
}

RayScene::~RayScene() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

std::vector<PixelHit> RayScene::trace_camera(const Camera& camera) const {
  const glm::vec3 forward = glm::normalize(camera.target - camera.eye);
  const glm::vec3 right = glm::normalize(glm::cross(forward, camera.up));
  const glm::vec3 up = glm::cross(right, forward);
  const float half_height = std::tan(0.5f * glm::radians(camera.fov_y_degrees));
  const float half_width = half_height * camera.width / camera.height;
  std::vector<std::vector<PixelHit>> rows(camera.height);
  Progress progress("primary rays", camera.height);
  parallel_for(camera.height, 4, [&](std::size_t y0, std::size_t y1) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (std::size_t y = y0; y < y1; ++y) {
      for (int x = 0; x < camera.width; ++x) {
        const float sx = (2.0f * (x + 0.5f) / camera.width - 1.0f) * half_width;
        const float sy = (1.0f - 2.0f * (y + 0.5f) / camera.height) * half_height;
        const glm::vec3 direction = glm::normalize(forward + sx * right + sy * up);
        RTCRayHit rayhit{};
        rayhit.ray = make_ray(camera.eye, direction, 0.0f, std::numeric_limits<float>::infinity());
        rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene_, &context, &rayhit);
        if (rayhit.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
        const glm::uvec3 tri = mesh_.triangles[rayhit.hit.primID];
        const float u = rayhit.hit.u, v = rayhit.hit.v;
        const glm::vec3 position = camera.eye + rayhit.ray.tfar * direction;
        glm::vec3 normal = (1.0f - u - v) * mesh_.normals[tri.x] + u * mesh_.normals[tri.y] + v * mesh_.normals[tri.z];
        if (!(glm::length(normal) > 0.0f)) normal = glm::vec3(rayhit.hit.Ng_x, rayhit.hit.Ng_y, rayhit.hit.Ng_z);
        if (!(glm::length(normal) > 0.0f)) normal = -direction;  // degenerate triangle: face the viewer
        rows[y].push_back({static_cast<uint32_t>(y * camera.width + x), position, glm::normalize(normal), -direction});
      }
    }
  }, &progress);
  std::vector<PixelHit> hits;
  for (auto& row : rows) hits.insert(hits.end(), row.begin(), row.end());
  return hits;
}

bool RayScene::light_visible(glm::vec3 origin, glm::vec3 normal, const Light& light) const {
  glm::vec3 direction;
  float tfar = std::numeric_limits<float>::infinity();
  if (light.type == Light::Type::Directional) {
    direction = -light.direction;
  } else {
    const glm::vec3 d = light.position - origin;
    const float distance = glm::length(d);
    if (!(distance > offset_)) return true;  // the light sits on the surface
    direction = d / distance;
    tfar = distance - offset_;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray = make_ray(origin + offset_ * normal, direction, offset_, tfar);
  rtcOccluded1(scene_, &context, &ray);
  return ray.tfar >= 0.0f;  // Embree sets tfar to -inf on a hit
}

std::vector<float> RayScene::coverage(const SampleSet& samples, const std::vector<Light>& lights) const {
  const std::size_t n = samples.positions.size();
  std::vector<float> fractions(n * lights.size(), 0.0f);
  Progress progress("occlusion rays", n);
  parallel_for(n, 64, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const int first = samples.coverage_offsets[i], last = samples.coverage_offsets[i + 1];
      for (std::size_t l = 0; l < lights.size(); ++l) {
        int reached = 0;
        for (int p = first; p < last; ++p) {
          const glm::vec3 position = samples.coverage_positions[p], normal = samples.coverage_normals[p];
          const glm::vec3 towards = lights[l].type == Light::Type::Directional ? -lights[l].direction
                                                                               : lights[l].position - position;
          if (glm::dot(normal, towards) > 0.0f && light_visible(position, normal, lights[l])) ++reached;
        }
        fractions[i * lights.size() + l] = static_cast<float>(reached) / static_cast<float>(last - first);
      }
    }
  }, &progress);
  return fractions;
}

}  // namespace sss
