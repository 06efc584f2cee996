#include "inspect3d/sim/raycaster.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "inspect3d/core/error.hpp"

namespace inspect3d::sim {

namespace {

void throw_on_device_error(RTCDevice device, const char* what) {
  const RTCError err = rtcGetDeviceError(device);
  if (err != RTC_ERROR_NONE)
    throw Error(std::string("Embree: ") + what + " failed (error " + std::to_string(err) + ")");
}

RTCGeometry make_triangle_geometry(RTCDevice device, const TriangleMesh& mesh) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.triangles.size()));
  if (v == nullptr || idx == nullptr) throw_on_device_error(device, "buffer allocation");
  for (size_t i = 0; i < mesh.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) v[3 * i + k] = mesh.vertices[i][k];
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const int vi = mesh.triangles[i][k];
      if (vi < 0 || static_cast<size_t>(vi) >= mesh.vertices.size())
        throw Error("scene mesh: triangle " + std::to_string(i) + " references vertex " +
                    std::to_string(vi) + " of " + std::to_string(mesh.vertices.size()));
      idx[3 * i + k] = static_cast<unsigned>(vi);
    }
  }
  rtcCommitGeometry(g);
  return g;
}

RTCGeometry make_sphere_geometry(RTCDevice device, const std::vector<SphereObject>& spheres) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), spheres.size()));
  if (v == nullptr) throw_on_device_error(device, "buffer allocation");
  for (size_t i = 0; i < spheres.size(); ++i) {
    for (int k = 0; k < 3; ++k) v[4 * i + k] = static_cast<float>(spheres[i].centre[k]);
    v[4 * i + 3] = static_cast<float>(spheres[i].radius);
  }
  rtcCommitGeometry(g);
  return g;
}

bool finite_ray(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  return o.allFinite() && d.allFinite();
}

void fill_ray(RTCRayHit16& rh, int i, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
              double tfar) {
  rh.ray.org_x[i] = static_cast<float>(o.x());
  rh.ray.org_y[i] = static_cast<float>(o.y());
  rh.ray.org_z[i] = static_cast<float>(o.z());
  rh.ray.dir_x[i] = static_cast<float>(d.x());
  rh.ray.dir_y[i] = static_cast<float>(d.y());
  rh.ray.dir_z[i] = static_cast<float>(d.z());
  rh.ray.tnear[i] = 0.0f;
  rh.ray.tfar[i] = static_cast<float>(tfar);
  rh.ray.time[i] = 0.0f;
  rh.ray.mask[i] = 0xFFFFFFFFu;
  rh.ray.id[i] = static_cast<unsigned>(i);
  rh.ray.flags[i] = 0;
  rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID[i] = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
}

// Every lane Embree may read must hold a well-formed ray, including the lanes switched off in the
// valid mask: below AVX-512, Embree splits a 16-ray packet into narrower ones and its kernels
// assert on all lanes of those (Debian's build keeps its assertions). A disabled lane is a finite
// ray with an empty segment (tnear > tfar), which every code path treats as inactive.
void fill_disabled_ray(RTCRayHit16& rh, int i) {
  fill_ray(rh, i, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.0);
  rh.ray.tnear[i] = 1.0f;
}

bool cpu_has(const std::string& isa) {
  __builtin_cpu_init();
  if (isa == "sse4.2") return __builtin_cpu_supports("sse4.2");
  if (isa == "avx") return __builtin_cpu_supports("avx");
  if (isa == "avx2") return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  // Embree's AVX-512 kernels are the Skylake-X set.
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
         __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512vl");
}

std::string join_names(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

std::vector<std::string> embree_isas_supported() {
  std::vector<std::string> out;
  for (const auto& isa : embree_isa_names())
    if (cpu_has(isa)) out.push_back(isa);
  return out;
}

std::string embree_device_config(const RaycasterOptions& options) {
  std::string isa = options.isa, source = "RaycasterOptions.isa";
  if (isa.empty()) {
    const char* env = std::getenv(kEmbreeIsaEnv);
    if (env == nullptr || *env == '\0') return "";
    isa = env, source = std::string("environment variable ") + kEmbreeIsaEnv;
  }
  const auto& known = embree_isa_names();
  if (std::find(known.begin(), known.end(), isa) == known.end())
    throw InputError(source + ": unknown Embree ISA '" + isa + "' (known: " + join_names(known) +
                     ")");
  if (!cpu_has(isa))
    throw InputError(
        source + ": Embree ISA '" + isa +
        "' is not supported by this CPU (supported: " + join_names(embree_isas_supported()) + ")");
  return "max_isa=" + isa;
}

struct Raycaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  unsigned mesh_count = 0;
  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }
};

Raycaster::Raycaster(const Scene& scene, const RaycasterOptions& options)
    : scene_(scene), impl_(std::make_unique<Impl>()) {
  const std::string config = embree_device_config(options);
  impl_->device = rtcNewDevice(config.empty() ? nullptr : config.c_str());
  if (impl_->device == nullptr) throw Error("Embree: cannot create a device");
  if (!scene.spheres.empty() &&
      rtcGetDeviceProperty(impl_->device, RTC_DEVICE_PROPERTY_POINT_GEOMETRY_SUPPORTED) == 0)
    throw Error("Embree: this build lacks point (sphere) geometry");
  impl_->scene = rtcNewScene(impl_->device);
  // ROBUST: watertight traversal, so rays through shared edges of a planar mesh never slip
  // through (a hole would be a false "no surface" in the ground truth).
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  impl_->mesh_count = static_cast<unsigned>(scene.meshes.size());
  for (unsigned i = 0; i < impl_->mesh_count; ++i) {
    if (scene.meshes[i].mesh.empty()) continue;
    RTCGeometry g = make_triangle_geometry(impl_->device, scene.meshes[i].mesh);
    rtcAttachGeometryByID(impl_->scene, g, i);
    rtcReleaseGeometry(g);
  }
  if (!scene.spheres.empty()) {
    RTCGeometry g = make_sphere_geometry(impl_->device, scene.spheres);
    rtcAttachGeometryByID(impl_->scene, g, impl_->mesh_count);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(impl_->scene);
  throw_on_device_error(impl_->device, "scene build");
}

Raycaster::~Raycaster() = default;

const Material& Raycaster::material(std::uint32_t object) const {
  if (object < impl_->mesh_count) return scene_.meshes[object].material;
  return scene_.spheres[object - impl_->mesh_count].material;
}

void Raycaster::refine(const Eigen::Vector3d& o, const Eigen::Vector3d& d, SurfaceHit& h) const {
  if (h.object < impl_->mesh_count) {
    // Intersect the double-precision ray with the plane of the hit triangle (float vertices are
    // the geometry's definition; only the traversal arithmetic was float).
    const TriangleMesh& m = scene_.meshes[h.object].mesh;
    const Eigen::Vector3i& f = m.triangles[h.primitive];
    const Eigen::Vector3d a = m.vertices[f[0]].cast<double>();
    const Eigen::Vector3d n =
        (m.vertices[f[1]].cast<double>() - a).cross(m.vertices[f[2]].cast<double>() - a);
    const double nd = n.dot(d);
    if (std::abs(nd) > 1e-300) h.t = n.dot(a - o) / nd;
    h.normal = n.normalized();
  } else {
    // Sphere: solve |o + t d - c|^2 = r^2 in double; keep the root closest to Embree's float t.
    const SphereObject& s = scene_.spheres[h.object - impl_->mesh_count];
    const Eigen::Vector3d oc = o - s.centre;
    const double b = oc.dot(d);
    const double c = oc.squaredNorm() - s.radius * s.radius;
    const double disc = std::max(0.0, b * b - c);
    // Stable form: q = -b - sign(b) sqrt(disc); roots q and c / q.
    const double q = -b - std::copysign(std::sqrt(disc), b);
    const double t1 = q, t2 = q != 0.0 ? c / q : q;
    h.t = std::abs(t1 - h.t) < std::abs(t2 - h.t) ? t1 : t2;
    h.normal = (o + h.t * d - s.centre) / s.radius;
  }
  h.point = o + h.t * d;
}

void Raycaster::intersect_packet(int count, const Eigen::Vector3d* origins,
                                 const Eigen::Vector3d* dirs, SurfaceHit* hits,
                                 bool coherent) const {
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[kPacketSize];
  for (int i = 0; i < kPacketSize; ++i) {
    const bool on = i < count && finite_ray(origins[i], dirs[i]);
    valid[i] = on ? -1 : 0;
    if (on)
      fill_ray(rh, i, origins[i], dirs[i], std::numeric_limits<float>::infinity());
    else
      fill_disabled_ray(rh, i);
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags =
      coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  rtcIntersect16(valid, impl_->scene, &ctx, &rh);
  for (int i = 0; i < count; ++i) {
    SurfaceHit& h = hits[i];
    h = SurfaceHit{};
    const unsigned geom = rh.hit.geomID[i];
    if (valid[i] == 0 || geom == RTC_INVALID_GEOMETRY_ID) continue;
    h.object = geom < impl_->mesh_count ? geom : impl_->mesh_count + rh.hit.primID[i];
    h.primitive = geom < impl_->mesh_count ? rh.hit.primID[i] : 0;
    h.t = rh.ray.tfar[i];
    refine(origins[i], dirs[i], h);
  }
}

SurfaceHit Raycaster::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                double tfar) const {
  SurfaceHit h;
  intersect_packet(1, &origin, &dir, &h, false);
  if (h.hit() && !(h.t < tfar)) h = SurfaceHit{};
  return h;
}

void Raycaster::occluded_packet(int count, const Eigen::Vector3d* origins,
                                const Eigen::Vector3d* dirs, const double* tfar, const bool* active,
                                bool* occluded) const {
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[kPacketSize];
  bool any = false;
  for (int i = 0; i < kPacketSize; ++i) {
    // !(tfar > 0) also catches NaN; an infinite tfar is a valid segment.
    const bool on = i < count && active[i] && finite_ray(origins[i], dirs[i]) && tfar[i] > 0.0;
    valid[i] = on ? -1 : 0;
    any = any || on;
    if (on)
      fill_ray(rh, i, origins[i], dirs[i], tfar[i]);
    else
      fill_disabled_ray(rh, i);
  }
  for (int i = 0; i < count; ++i) occluded[i] = false;
  if (!any) return;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // shadow rays converge on the projector
  rtcOccluded16(valid, impl_->scene, &ctx, &rh.ray);
  for (int i = 0; i < count; ++i)
    occluded[i] = valid[i] != 0 && rh.ray.tfar[i] == -std::numeric_limits<float>::infinity();
}

bool Raycaster::occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                         double tfar) const {
  const bool active = true;
  bool result = false;
  occluded_packet(1, &origin, &dir, &tfar, &active, &result);
  return result;
}

}  // namespace inspect3d::sim
