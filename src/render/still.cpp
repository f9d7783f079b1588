// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/render/still.h"

#include <embree3/rtcore.h>
#include <stb_image.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "serpentine/core/error.h"
#include "serpentine/core/hash.h"
#include "serpentine/core/progress.h"

namespace serpentine {
namespace {

/// Embree reports errors through one callback, registered once per device; the first is kept
/// and turned into an exception at the next check.
struct Device {
  RTCDevice handle = nullptr;
  std::string error;
  Device() {
    handle = rtcNewDevice(nullptr);
    if (!handle) throw InternalError("Embree: cannot create a device");
    rtcSetDeviceErrorFunction(
        handle,
        [](void* self, RTCError, const char* msg) {
          auto* d = static_cast<Device*>(self);
          if (d->error.empty()) d->error = msg ? msg : "unknown error";
        },
        this);
  }
  ~Device() { rtcReleaseDevice(handle); }
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;
  void check() const {
    if (!error.empty()) throw InternalError("Embree: " + error);
  }
};

struct Scene {
  RTCScene handle = nullptr;
  ~Scene() {
    if (handle) rtcReleaseScene(handle);
  }
};

/// Small, fast, reproducible random numbers (PCG32).
struct Rng {
  std::uint64_t state;
  explicit Rng(std::uint64_t seed) : state(seed * 6364136223846793005ULL + 1442695040888963407ULL) { next(); }
  std::uint32_t next() {
    const std::uint64_t old = state;
    state = old * 6364136223846793005ULL + 1442695040888963407ULL;
    const auto xorshifted = std::uint32_t(((old >> 18u) ^ old) >> 27u);
    const auto rot = std::uint32_t(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32 - rot) & 31));
  }
  double uniform() { return next() * (1.0 / 4294967296.0); }
};

double to_srgb(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}

/// An orthonormal pair spanning the plane orthogonal to unit `n`.
std::pair<Vec3, Vec3> tangents(const Vec3& n) {
  const Vec3 t =
      std::abs(n.x()) < 0.9 ? n.cross(Vec3::UnitX()).normalized() : n.cross(Vec3::UnitY()).normalized();
  return {t, n.cross(t)};
}

/// A cosine-distributed direction about unit `n` from a point `r` of the unit square.
Vec3 cosine_hemisphere(const Vec3& n, const Vec2& r) {
  const double phi = 2 * kPi * r.x(), sr = std::sqrt(r.y());
  const auto [t, bt] = tangents(n);
  return (std::cos(phi) * sr * t + std::sin(phi) * sr * bt + std::sqrt(1 - r.y()) * n).normalized();
}

/// A direction within `radius` radians of unit `d`, uniform over the cone's disc, from `r`.
Vec3 in_cone(const Vec3& d, double radius, const Vec2& r) {
  if (radius <= 0) return d;
  const double phi = 2 * kPi * r.x(), rho = std::tan(radius) * std::sqrt(r.y());
  const auto [t, bt] = tangents(d);
  return (d + rho * (std::cos(phi) * t + std::sin(phi) * bt)).normalized();
}

/// The point of the unit square for a pixel's sample `s` of one effect: stratum (s·step mod n²) of an
/// n × n grid, jittered, shifted by the pixel's own `shift` (Cranley–Patterson rotation). A pixel's
/// samples cover the square evenly, the camera's, the occlusion's and each light's in a different
/// order, so their errors do not line up.
Vec2 stratified(int s, int n, int step, const Vec2& shift, Rng& rng) {
  const int i = int((std::int64_t(s) * step) % (std::int64_t(n) * n));
  const double x = (i % n + rng.uniform()) / n + shift.x(), y = (i / n + rng.uniform()) / n + shift.y();
  return {x - std::floor(x), y - std::floor(y)};
}

/// The smallest step >= `want` with no factor in common with n² (n² = 1: 1).
int coprime_step(int n, int want) {
  const int m = n * n;
  if (m <= 1) return 1;
  for (int k = want;; ++k)
    if (std::gcd(k, m) == 1) return k;
}

constexpr std::size_t kMaxLights = 4;  // the camera rig's lights (camera_lights) the still shades

/// The samples of one camera sample for the shading: the occlusion ray's and each light's.
struct ShadeSample {
  Vec2 occlusion;
  std::array<Vec2, kMaxLights> light;
};

RTCRay make_ray(const Vec3& o, const Vec3& d, double tnear, double tfar) {
  RTCRay ray{};
  ray.org_x = float(o.x()), ray.org_y = float(o.y()), ray.org_z = float(o.z());
  ray.dir_x = float(d.x()), ray.dir_y = float(d.y()), ray.dir_z = float(d.z());
  ray.tnear = float(tnear);
  ray.tfar = float(tfar);
  ray.mask = 0xFFFFFFFF;
  return ray;
}

constexpr unsigned kOpaque = 1, kTransparent = 2;  // Embree geometry masks
constexpr int kMaxLayers = 8;                      // transparent surfaces a primary ray passes
const Vec3 kInk = Vec3::Constant(0.012);           // linear: sRGB 0.1, the ink of the outlines

class Renderer {
 public:
  Renderer(const Assembly& a, const StillOptions& o) : a_(a), o_(o) {
    scene_.handle = rtcNewScene(device_.handle);
    // Watertight: a ray through a shared edge hits one of its triangles, never the gap between
    // (the outlines' probes, on a regular grid, would draw every such miss as a silhouette).
    rtcSetSceneFlags(scene_.handle, RTC_SCENE_FLAG_ROBUST);
    for (const Part& p : a.parts) {
      if (p.mesh.triangles.empty()) continue;
      RTCGeometry g = rtcNewGeometry(device_.handle, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                            3 * sizeof(float), p.mesh.positions.size()));
      auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
          g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), p.mesh.triangles.size()));
      device_.check();
      for (std::size_t i = 0; i < p.mesh.positions.size(); ++i) {
        const Vec3& q = p.mesh.positions[i];
        v[3 * i] = float(q.x()), v[3 * i + 1] = float(q.y()), v[3 * i + 2] = float(q.z());
      }
      for (std::size_t i = 0; i < p.mesh.triangles.size(); ++i)
        for (int k = 0; k < 3; ++k) t[3 * i + std::size_t(k)] = unsigned(p.mesh.triangles[i][std::size_t(k)]);
      // Transparent parts (base colour alpha < 1) are seen through and cast no shadow: shadow and
      // occlusion rays only test mask kOpaque.
      rtcSetGeometryMask(g, p.material.base_color.a < 1 ? kTransparent : kOpaque);
      rtcCommitGeometry(g);
      geometry_part_.push_back(&p);
      rtcAttachGeometryByID(scene_.handle, g, unsigned(geometry_part_.size() - 1));
      rtcReleaseGeometry(g);
      triangles_ += p.mesh.triangles.size();
    }
    rtcCommitScene(scene_.handle);
    device_.check();
    const auto [lo, hi] = a.bounds();
    scale_ = (hi - lo).norm();
    lights_ = camera_lights(a.camera);
    if (lights_.size() > kMaxLights) throw InternalError("the still shades at most 4 lights");
    forward_ = a.camera.forward();
    true_up_ = a.camera.true_up();
    // The ground lies across the scene's up (a table under a camera looking down at it), not the
    // camera's own true up; the scene reader makes sure up is not along the view.
    up_ = a.camera.up.normalized();
    // The depth cue's range and the ground's height: the nearest and farthest vertex in view depth,
    // the lowest along the camera's up.
    near_ = 1e300, far_ = -1e300, ground_height_ = 1e300;
    for (const Part& p : a.parts)
      for (const Vec3& q : p.mesh.positions) {
        const double z = (q - a.camera.position).dot(forward_);
        near_ = std::min(near_, z), far_ = std::max(far_, z);
        ground_height_ = std::min(ground_height_, q.dot(up_));
      }
    near_ = std::max(near_, 0.0);
    if (o_.look.ground > 0) ground_areas(lo, hi);
    // Steps coprime to n² visit every stratum once per n² samples, each effect in its own order.
    strata_ = std::max(1, int(std::ceil(std::sqrt(double(o_.spp)))));
    steps_ = {coprime_step(strata_, 5), coprime_step(strata_, 7), coprime_step(strata_, 11),
              coprime_step(strata_, 13), coprime_step(strata_, 17)};
    // The textures, decoded once (8-bit RGBA; a texture that does not decode is left out).
    for (const Texture& t : a.textures) {
      Image img;
      int w = 0, h = 0, channels = 0;
      stbi_uc* data = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(t.bytes.data()),
                                            int(t.bytes.size()), &w, &h, &channels, 4);
      if (data) {
        img.width = w, img.height = h;
        img.rgba.assign(data, data + std::size_t(w) * std::size_t(h) * 4);
        stbi_image_free(data);
      }
      textures_.push_back(std::move(img));
    }
  }

  RgbaImage render(StillStats* stats, Progress* progress) {
    const auto t0 = std::chrono::steady_clock::now();
    const int w = o_.width ? o_.width : a_.image.width, h = o_.height ? o_.height : a_.image.height;
    RgbaImage img;
    img.width = w;
    img.height = h;
    img.pixels.assign(std::size_t(w) * std::size_t(h) * 4, 0);
    std::atomic<std::uint64_t> rays{0};
    std::atomic<int> rows_done{0};
    std::mutex progress_mutex;
    const ImageSize size{w, h};
    camera_rays_.emplace(a_.camera, size);
    if (o_.look.outline_px > 0) {
      const Activity shown("outlines");
      ink_ = ink(size, rays);
    }
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& range) {
      std::uint64_t local_rays = 0;
      for (int y = range.begin(); y != range.end(); ++y) {
        for (int x = 0; x < w; ++x) shade_pixel(img, size, x, y, local_rays);
        const int done = ++rows_done;
        if (progress) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          progress->update(std::size_t(done));
        }
      }
      rays += local_rays;
    });
    device_.check();
    if (stats) {
      stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      stats->rays = rays;
      stats->triangles = triangles_;
    }
    return img;
  }

 private:
  /// One camera sample of a pixel while its packet is traced: its own random numbers (so the
  /// result does not depend on which samples share a packet), its ray, and what it has gathered.
  struct Lane {
    Rng rng{0};
    int s = 0;
    Vec3 dir = Vec3::Zero();
    double tnear = 0, transmitted = 1, alpha = 0;
    Vec3 sum = Vec3::Zero();
    bool live = true;
  };
  static constexpr int kPacket = 8;  // camera samples traced together (rtcIntersect8, rtcOccluded8)

  void shade_pixel(RgbaImage& img, const ImageSize& size, int x, int y, std::uint64_t& rays) const {
    const std::uint64_t pixel = std::uint64_t(y) * std::uint64_t(size.width) + std::uint64_t(x);
    Rng rng((std::uint64_t(o_.seed) << 32) ^ pixel);
    const int n = strata_;
    std::array<Vec2, 5> shift;  // the occlusion's and each light's rotation of the strata
    for (Vec2& v : shift) v = {rng.uniform(), rng.uniform()};
    Vec3 sum = Vec3::Zero();
    double alpha = 0;
    std::array<Lane, kPacket> lanes;
    for (int s0 = 0; s0 < o_.spp; s0 += kPacket) {
      const int m = std::min(kPacket, o_.spp - s0);
      for (int i = 0; i < m; ++i) {
        Lane& l = lanes[std::size_t(i)];
        l = Lane{};
        l.s = s0 + i;
        // Neighbouring samples' seeds mixed apart (SplitMix64's step), so their streams are unrelated.
        l.rng = Rng(mix64(((std::uint64_t(o_.seed) << 40) ^ (pixel << 12) ^ std::uint64_t(l.s)) +
                          0x9e3779b97f4a7c15ULL));
        // Stratified: sample s in cell (s mod n, s div n) of an n x n grid over the pixel.
        const double jx = (l.s % n + l.rng.uniform()) / n, jy = ((l.s / n) % n + l.rng.uniform()) / n;
        l.dir = camera_rays_->direction({x + jx, y + jy}).normalized();
      }
      trace_packet(lanes, m, shift, rays);
      for (int i = 0; i < m; ++i) sum += lanes[std::size_t(i)].sum, alpha += lanes[std::size_t(i)].alpha;
    }
    sum /= o_.spp;
    alpha /= o_.spp;
    if (!ink_.empty()) {  // ink over everything: (1 - q) of the picture, q of the ink
      const double q = ink_[std::size_t(y) * std::size_t(size.width) + std::size_t(x)];
      sum = (1 - q) * sum + q * kInk;
      alpha = (1 - q) * alpha + q;
    }
    std::uint8_t* px = img.at(x, y);
    if (o_.background) {
      const Vec3 c = sum + (1 - alpha) * background();
      for (int k = 0; k < 3; ++k) px[k] = std::uint8_t(std::lround(255 * to_srgb(c[k])));
      px[3] = 255;
    } else {
      for (int k = 0; k < 3; ++k)
        px[k] = std::uint8_t(std::lround(255 * to_srgb(alpha > 0 ? sum[k] / alpha : 0)));
      px[3] = std::uint8_t(std::lround(255 * alpha));
    }
  }

  /// The shading sample of lane `l` (its occlusion's and lights' points of the unit square).
  ShadeSample shade_sample(Lane& l, const std::array<Vec2, 5>& shift) const {
    auto sample = [&](std::size_t k) {
      return o_.stratified ? stratified(l.s, strata_, steps_[k], shift[k], l.rng)
                           : Vec2(l.rng.uniform(), l.rng.uniform());
    };
    ShadeSample ss;
    ss.occlusion = sample(0);
    for (std::size_t k = 0; k < ss.light.size(); ++k) ss.light[k] = sample(k + 1);
    return ss;
  }

  /// The first `m` lanes' rays through the scene, front to back through transparent surfaces
  /// (each adds its colour by its alpha), as packets: the camera rays of every layer, then the
  /// occlusion rays of the hits, then each shadow-casting light's (docs/tubes.md, "Measured").
  void trace_packet(std::array<Lane, kPacket>& lanes, int m, const std::array<Vec2, 5>& shift,
                    std::uint64_t& rays) const {
    RTCIntersectContext coherent, incoherent;
    rtcInitIntersectContext(&coherent);
    coherent.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcInitIntersectContext(&incoherent);
    const Vec3& eye = a_.camera.position;
    for (int layer = 0; layer < kMaxLayers; ++layer) {
      alignas(32) int valid[kPacket] = {};
      RTCRayHit8 rh8{};
      int count = 0;
      for (int i = 0; i < kPacket; ++i) {
        const Lane& l = lanes[std::size_t(i)];
        rh8.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        if (i >= m || !l.live || l.transmitted <= 0.004) continue;
        valid[i] = -1, ++count;
        rh8.ray.org_x[i] = float(eye.x()), rh8.ray.org_y[i] = float(eye.y()),
        rh8.ray.org_z[i] = float(eye.z());
        rh8.ray.dir_x[i] = float(l.dir.x()), rh8.ray.dir_y[i] = float(l.dir.y()),
        rh8.ray.dir_z[i] = float(l.dir.z());
        rh8.ray.tnear[i] = float(l.tnear), rh8.ray.tfar[i] = 1e30f, rh8.ray.mask[i] = 0xFFFFFFFF;
      }
      if (count == 0) break;
      rtcIntersect8(valid, scene_.handle, layer == 0 ? &coherent : &incoherent, &rh8);
      rays += std::uint64_t(count);
      std::array<Prepared, kPacket> hit;
      std::array<bool, kPacket> shaded{};
      for (int i = 0; i < kPacket; ++i) {
        if (!valid[i]) continue;
        Lane& l = lanes[std::size_t(i)];
        if (rh8.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
          l.live = false;
          continue;
        }
        const RTCRayHit rh = lane_of(rh8, i);
        hit[std::size_t(i)] = prepare(rh, l.dir, shade_sample(l, shift));
        shaded[std::size_t(i)] = true;
      }
      // The occlusion rays, then a shadow ray per shadow-casting light facing the surface.
      for (std::size_t k = 0; k <= lights_.size(); ++k) {
        alignas(32) int want[kPacket] = {};
        RTCRay8 r8{};
        int n = 0;
        for (int i = 0; i < kPacket; ++i) {
          const Prepared& p = hit[std::size_t(i)];
          if (!shaded[std::size_t(i)] || !(k == 0 ? p.occlusion_ray : p.shadow_ray[k - 1])) continue;
          const Vec3& d = k == 0 ? p.occlusion_dir : p.light_dir[k - 1];
          want[i] = -1, ++n;
          r8.org_x[i] = float(p.origin.x()), r8.org_y[i] = float(p.origin.y()),
          r8.org_z[i] = float(p.origin.z());
          r8.dir_x[i] = float(d.x()), r8.dir_y[i] = float(d.y()), r8.dir_z[i] = float(d.z());
          r8.tnear[i] = float(1e-4 * scale_), r8.tfar[i] = float(k == 0 ? 0.08 * scale_ : 1e30);
          r8.mask[i] = kOpaque;
        }
        if (n == 0) continue;
        rtcOccluded8(want, scene_.handle, &incoherent, &r8);
        rays += std::uint64_t(n);
        for (int i = 0; i < kPacket; ++i)
          if (want[i] && r8.tfar[i] < 0) {
            Prepared& p = hit[std::size_t(i)];
            (k == 0 ? p.occluded : p.shadowed[k - 1]) = true;
          }
      }
      for (int i = 0; i < kPacket; ++i) {
        if (!shaded[std::size_t(i)]) continue;
        Lane& l = lanes[std::size_t(i)];
        const double a = std::clamp(geometry_part_[rh8.hit.geomID[i]]->material.base_color.a, 0.0, 1.0);
        // Depth cueing: a far surface gives way to the background (or, over no background, to
        // transparency) by its share of the assembly's depth.
        const double f = fade(double(rh8.ray.tfar[i]) * l.dir.dot(forward_));
        const Vec3 c = finish(hit[std::size_t(i)]);
        const Vec3 faded = o_.background ? Vec3((1 - f) * c + f * background()) : Vec3((1 - f) * c);
        l.sum += l.transmitted * a * faded;
        l.alpha += l.transmitted * a * (o_.background ? 1 : 1 - f);
        l.transmitted *= 1 - a;
        l.tnear = double(rh8.ray.tfar[i]) + 1e-5 * scale_;
      }
    }
    // What the ray meets beyond every surface: the ground's shadow, a black layer as dark as the
    // shadow (so over no background it is black of that opacity, as Blender's shadow catcher).
    if (o_.look.ground <= 0) return;
    for (int i = 0; i < m; ++i) {
      Lane& l = lanes[std::size_t(i)];
      if (l.transmitted <= 0.004) continue;
      const double ud = l.dir.dot(up_);
      const double tg = ud < -1e-9 ? (ground_height_ - eye.dot(up_)) / ud : -1;
      if (tg > l.tnear)
        l.alpha += l.transmitted * ground_shadow(eye + tg * l.dir, shade_sample(l, shift), rays) *
                   (1 - fade(tg * l.dir.dot(forward_)));
    }
  }

  /// Lane `i` of a packet's hits, as a single ray's.
  static RTCRayHit lane_of(const RTCRayHit8& p, int i) {
    RTCRayHit rh{};
    rh.ray.org_x = p.ray.org_x[i], rh.ray.org_y = p.ray.org_y[i], rh.ray.org_z = p.ray.org_z[i];
    rh.ray.dir_x = p.ray.dir_x[i], rh.ray.dir_y = p.ray.dir_y[i], rh.ray.dir_z = p.ray.dir_z[i];
    rh.ray.tnear = p.ray.tnear[i], rh.ray.tfar = p.ray.tfar[i];
    rh.hit.Ng_x = p.hit.Ng_x[i], rh.hit.Ng_y = p.hit.Ng_y[i], rh.hit.Ng_z = p.hit.Ng_z[i];
    rh.hit.u = p.hit.u[i], rh.hit.v = p.hit.v[i];
    rh.hit.primID = p.hit.primID[i], rh.hit.geomID = p.hit.geomID[i];
    return rh;
  }

  /// The first surface of any part along the ray from the eye in unit direction `dir`, past `tnear`.
  RTCRayHit intersect(const Vec3& dir, double tnear, std::uint64_t& rays) const {
    RTCRayHit rh{};
    rh.ray = make_ray(a_.camera.position, dir, tnear, 1e30);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcIntersect1(scene_.handle, &ctx, &rh);
    ++rays;
    return rh;
  }

  bool occluded(const Vec3& o, const Vec3& d, double tfar, std::uint64_t& rays) const {
    RTCRay ray = make_ray(o, d, 1e-4 * scale_, tfar);
    ray.mask = kOpaque;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcOccluded1(scene_.handle, &ctx, &ray);
    ++rays;
    return ray.tfar < 0;
  }

  Vec3 background() const { return {o_.background->r, o_.background->g, o_.background->b}; }

  /// The depth cue's share of the background at view depth `z`: none at the assembly's nearest
  /// vertex, `depth_cue` at its farthest and beyond.
  double fade(double z) const {
    if (o_.look.depth_cue <= 0 || far_ <= near_) return 0;
    return o_.look.depth_cue * std::clamp((z - near_) / (far_ - near_), 0.0, 1.0);
  }

  /// A rectangle of the ground, in the coordinates of ground_axes_.
  struct Area {
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    void add(const Vec2& q) {
      for (int i = 0; i < 2; ++i) lo[i] = std::min(lo[i], q[i]), hi[i] = std::max(hi[i], q[i]);
    }
    void widen(double by) {
      for (int i = 0; i < 2; ++i) lo[i] -= by, hi[i] += by;
    }
    bool contains(const Vec2& q) const {
      return q.x() >= lo[0] && q.x() <= hi[0] && q.y() >= lo[1] && q.y() <= hi[1];
    }
  };

  Vec2 on_ground(const Vec3& p) const { return {p.dot(ground_axes_.first), p.dot(ground_axes_.second)}; }

  /// Where on the ground the assembly (inside the box {lo, hi}) can cast a shadow: per light, the
  /// box's corners projected down along the directions of the light's disc (its centre and eight
  /// points of its rim); for the occlusion, the box straight below, widened by the rays' reach.
  /// Ground points outside them are lit without a ray (most of the picture is such ground).
  void ground_areas(const Vec3& lo, const Vec3& hi) {
    ground_axes_ = tangents(up_);
    const double margin = 0.01 * scale_;
    auto corner = [&](int c) {
      return Vec3(c & 1 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(), c & 4 ? hi.z() : lo.z());
    };
    for (std::size_t k = 0; k < lights_.size() && k < shadow_areas_.size(); ++k) {
      const CameraLight& l = lights_[k];
      if (!l.shadows || up_.dot(l.direction) <= 0) continue;
      const auto [t, b] = tangents(l.direction);
      const double rim = std::tan(deg_to_rad(o_.light_radius_deg));
      for (int j = 0; j <= 8; ++j) {
        const double phi = 2 * kPi * j / 8;
        const Vec3 d =
            j == 8 ? l.direction : (l.direction + rim * (std::cos(phi) * t + std::sin(phi) * b)).normalized();
        for (int c = 0; c < 8; ++c) {
          const double height = corner(c).dot(up_) - ground_height_;
          shadow_areas_[k].add(on_ground(corner(c) - d * (height / std::max(d.dot(up_), 1e-6))));
        }
      }
      shadow_areas_[k].widen(margin);
    }
    for (int c = 0; c < 8; ++c) occlusion_area_.add(on_ground(corner(c)));
    occlusion_area_.widen(0.08 * scale_ + margin);  // the occlusion rays' reach
  }

  /// The ground's darkness at `p`: the share of the shadow-casting lights' light on the ground that
  /// the assembly holds back, with contact occlusion within the AO's reach, times `ground`.
  double ground_shadow(const Vec3& p, const ShadeSample& ss, std::uint64_t& rays) const {
    const Vec3 origin = p + 1e-4 * scale_ * up_;
    const Vec2 q = on_ground(p);
    double all = 0, lit = 0;
    for (std::size_t k = 0; k < lights_.size(); ++k) {
      const CameraLight& l = lights_[k];
      const double w = l.intensity * std::max(0.0, up_.dot(l.direction));
      if (!l.shadows || w <= 0) continue;
      all += w;
      if (k < shadow_areas_.size() && !shadow_areas_[k].contains(q)) {
        lit += w;
        continue;
      }
      const Vec3 towards = in_cone(l.direction, deg_to_rad(o_.light_radius_deg), ss.light[k]);
      if (!occluded(origin, towards, 1e30, rays)) lit += w;
    }
    double open = 1;  // half the ground's light is the sky's, which occlusion takes
    if (o_.ambient_occlusion > 0 && occlusion_area_.contains(q))
      open = 1 - 0.5 * o_.ambient_occlusion *
                     occluded(origin, cosine_hemisphere(up_, ss.occlusion), 0.08 * scale_, rays);
    return o_.look.ground * (1 - (all > 0 ? lit / all : 1) * open);
  }

  /// What an outline probe meets: a surface of part `id` (-1: nothing) at distance `t` along the
  /// unit ray and view depth `depth`, its shading normal toward the eye, and |cos| of the angle
  /// between the two.
  struct Probe {
    int id = -1;
    float t = 0, depth = 0, cos = 1;
    Eigen::Vector3f n = Eigen::Vector3f::Zero();
  };
  /// A probe through the first surface and through the first opaque one, with what each weighs in
  /// the picture (the front's alpha; the light that reaches the opaque one through those in front).
  struct Probes {
    Probe front, opaque;
    float front_weight = 0, opaque_weight = 0;
  };
  static constexpr int kInkGrid = 2;  // outline probes per pixel, across and down

  Probes probe(const Vec2& px, std::uint64_t& rays) const {
    const Vec3 dir = camera_rays_->direction(px).normalized();
    Probes g;
    double tnear = 0, transmitted = 1;
    for (int layer = 0; layer < kMaxLayers; ++layer) {
      const RTCRayHit rh = intersect(dir, tnear, rays);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;
      const Part& part = *geometry_part_[rh.hit.geomID];
      Probe p;
      p.id = int(rh.hit.geomID);
      p.t = rh.ray.tfar;
      p.depth = float(double(rh.ray.tfar) * dir.dot(forward_));
      Vec3 n = shading_normal(part, rh);
      if (n.dot(dir) > 0) n = -n;
      p.n = n.cast<float>();
      p.cos = float(std::abs(n.dot(dir)));
      const double a = std::clamp(part.material.base_color.a, 0.0, 1.0);
      if (layer == 0) g.front = p, g.front_weight = float(std::sqrt(a));  // a faint shell, a fainter line
      if (a >= 1) {
        g.opaque = p, g.opaque_weight = float(transmitted);
        break;
      }
      transmitted *= 1 - a;
      tnear = double(rh.ray.tfar) + 1e-5 * scale_;
    }
    return g;
  }

  /// The line between neighbouring probes `a` and `b`: 1 a silhouette (one meets nothing, or
  /// another part, or a surface farther than the two's slopes allow), 2 a crease (normals further
  /// apart than the crease angle), 0 none.
  int edge(const Probe& a, const Probe& b, double probe_angle) const {
    if (a.id < 0 && b.id < 0) return 0;
    if (a.id < 0 || b.id < 0 || a.id != b.id) return 1;
    // Along a continuous surface the distance changes by at most the footprint times the slopes
    // (tan of the angle to the ray, capped at 85 degrees); a jump beyond that is a fold behind.
    auto slope = [](float c) {
      const double cc = std::max(double(c), 0.087);
      return std::sqrt(1 - cc * cc) / cc;
    };
    const double footprint = std::min(a.t, b.t) * probe_angle;
    if (std::abs(double(b.t) - a.t) > 1.5 * footprint * (slope(a.cos) + slope(b.cos)) + 1e-4 * scale_)
      return 1;
    return double(a.n.dot(b.n)) < std::cos(deg_to_rad(o_.look.crease_deg)) ? 2 : 0;
  }

  /// The ink's coverage of every pixel (docs/architecture.md, "Looks"). Probes on a grid kInkGrid
  /// times finer than the pixels, in bands of rows with the lines' reach above and below, find the
  /// edges between neighbours; each edge marks its nearer probe with the weight of the surface
  /// there (faded by the depth cue). A probe is inked by the nearest marks: fully within half the
  /// line's width (0.6 of that for creases), falling to nothing one probe spacing further.
  std::vector<float> ink(const ImageSize& size, std::atomic<std::uint64_t>& rays) const {
    const int k = kInkGrid, gw = size.width * k, gh = size.height * k;
    const double silhouette = o_.look.outline_px * k / 2, crease = 0.6 * silhouette;  // in probe spacings
    const int reach = int(std::ceil(silhouette)) + 1;
    const double probe_angle = 2 * std::tan(deg_to_rad(a_.camera.fov_deg) / 2) / gh;
    std::vector<std::pair<int, int>> offsets;
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dx = -reach; dx <= reach; ++dx)
        if (dx * dx + dy * dy <= reach * reach) offsets.emplace_back(dx, dy);
    std::vector<float> coverage(std::size_t(size.width) * std::size_t(size.height), 0);
    constexpr int kBand = 32;  // pixel rows
    std::vector<Probes> probes;
    std::vector<std::array<float, 2>> marks;  // per probe: the silhouette's and the crease's weight
    for (int y0 = 0; y0 < size.height; y0 += kBand) {
      const int y1 = std::min(size.height, y0 + kBand);
      const int g0 = std::max(0, y0 * k - reach - 1), g1 = std::min(gh, y1 * k + reach + 1);
      const auto index = [&](int gx, int gy) {
        return std::size_t(gy - g0) * std::size_t(gw) + std::size_t(gx);
      };
      probes.assign(std::size_t(g1 - g0) * std::size_t(gw), Probes());
      marks.assign(probes.size(), {0.f, 0.f});
      tbb::parallel_for(tbb::blocked_range<int>(g0, g1), [&](const tbb::blocked_range<int>& r) {
        std::uint64_t local = 0;
        for (int gy = r.begin(); gy != r.end(); ++gy)
          for (int gx = 0; gx < gw; ++gx)
            probes[index(gx, gy)] = probe({(gx + 0.5) / k, (gy + 0.5) / k}, local);
        rays += local;
      });
      // Each probe against its four neighbours, front layer and opaque layer: an edge marks the
      // nearer of the two (of equal ones, the left or upper).
      tbb::parallel_for(tbb::blocked_range<int>(g0, g1), [&](const tbb::blocked_range<int>& r) {
        for (int gy = r.begin(); gy != r.end(); ++gy)
          for (int gx = 0; gx < gw; ++gx) {
            const std::size_t i = index(gx, gy);
            for (const auto& [dx, dy] :
                 {std::pair{1, 0}, std::pair{0, 1}, std::pair{-1, 0}, std::pair{0, -1}}) {
              if (gx + dx < 0 || gx + dx >= gw || gy + dy < g0 || gy + dy >= g1) continue;
              const std::size_t j = index(gx + dx, gy + dy);
              for (const bool front : {true, false}) {
                const Probe &a = front ? probes[i].front : probes[i].opaque,
                            &b = front ? probes[j].front : probes[j].opaque;
                if (a.id < 0 || (b.id >= 0 && (b.t < a.t || (b.t == a.t && dx + dy < 0)))) continue;
                const int e = edge(a, b, probe_angle);
                if (!e) continue;
                const float w = front ? probes[i].front_weight : probes[i].opaque_weight;
                const auto strength = float(w * (1 - fade(a.depth)));
                float& mark = marks[i][std::size_t(e - 1)];
                mark = std::max(mark, strength);
              }
            }
          }
      });
      tbb::parallel_for(tbb::blocked_range<int>(y0, y1), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y)
          for (int x = 0; x < size.width; ++x) {
            double sum = 0;
            for (int j = 0; j < k; ++j)
              for (int i = 0; i < k; ++i) {
                const int gx = x * k + i, gy = y * k + j;
                double q = 0;
                for (const auto& [dx, dy] : offsets) {
                  const int mx = gx + dx, my = gy + dy;
                  if (mx < 0 || my < g0 || mx >= gw || my >= g1) continue;
                  const auto& m = marks[index(mx, my)];
                  if (m[0] == 0 && m[1] == 0) continue;
                  const double d = std::sqrt(double(dx * dx + dy * dy));
                  q = std::max({q, m[0] * std::clamp(silhouette + 0.5 - d, 0.0, 1.0),
                                m[1] * std::clamp(crease + 0.5 - d, 0.0, 1.0)});
                }
                sum += q;
              }
            coverage[std::size_t(y) * std::size_t(size.width) + std::size_t(x)] = float(sum / (k * k));
          }
      });
    }
    return coverage;
  }

  /// The shading normal of a hit: interpolated from the vertices' normals, or the triangle's.
  static Vec3 shading_normal(const Part& part, const RTCRayHit& rh) {
    Vec3 n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    if (!part.mesh.normals.empty()) {
      const auto& tri = part.mesh.triangles[rh.hit.primID];
      const double u = rh.hit.u, v = rh.hit.v;
      n = (1 - u - v) * part.mesh.normals[std::size_t(tri[0])] + u * part.mesh.normals[std::size_t(tri[1])] +
          v * part.mesh.normals[std::size_t(tri[2])];
    }
    return n.normalized();
  }

  /// A hit's shading before its occlusion and shadow rays are traced: where they leave and where
  /// they go, and what each light adds if it is not in shadow.
  struct Prepared {
    Vec3 origin, ambient, occlusion_dir;
    bool occlusion_ray = false, occluded = false;
    std::array<Vec3, kMaxLights> light_dir, light;  ///< towards each light (a point of its disc); its term
    std::array<bool, kMaxLights> lit{}, shadow_ray{}, shadowed{};
  };

  /// Linear radiance of a hit: ambient (with occlusion) plus diffuse and a soft highlight per
  /// light; prepare() computes all but the secondary rays' answers, finish() adds them up.
  Prepared prepare(const RTCRayHit& rh, const Vec3& dir, const ShadeSample& ss) const {
    const Part& part = *geometry_part_[rh.hit.geomID];
    const auto& tri = part.mesh.triangles[rh.hit.primID];
    const double u = rh.hit.u, v = rh.hit.v;
    const Vec3 p = a_.camera.position + double(rh.ray.tfar) * dir;
    Vec3 n = shading_normal(part, rh);
    if (n.dot(dir) > 0) n = -n;
    // Secondary rays leave along the geometric normal: in concave places the interpolated normal
    // can point into the surface, and rays leaving along it shadow their own triangle (speckles).
    Vec3 ng = Vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z).normalized();
    if (ng.dot(dir) > 0) ng = -ng;
    Prepared out;
    out.origin = p + 1e-4 * scale_ * ng;
    const Material& m = part.material;
    const Vec3 albedo = base_color(part, tri, u, v);
    if (o_.ambient_occlusion > 0) {
      out.occlusion_ray = true;
      out.occlusion_dir = cosine_hemisphere(n, ss.occlusion);
    }
    // Ambient from a sky above and a darker ground below the camera's up, occluded.
    const double sky = 0.5 + 0.5 * n.dot(true_up_);
    out.ambient = (0.18 + 0.14 * sky) * albedo;
    // Metals keep part of the diffuse term: with no environment to reflect they would go flat.
    const double diffuse = 1 - 0.6 * m.metallic;
    const double shininess = 8 + 160 * (1 - m.roughness) * (1 - m.roughness);
    const Vec3 specular_colour = (1 - m.metallic) * Vec3::Constant(0.04) + m.metallic * albedo;
    for (std::size_t k = 0; k < lights_.size(); ++k) {
      const CameraLight& l = lights_[k];
      const double ndl = n.dot(l.direction);
      if (ndl <= 0) continue;
      // A light of some size: its shadow ray aims at a point of its disc, so shadow edges are soft.
      out.light_dir[k] = in_cone(l.direction, deg_to_rad(o_.light_radius_deg), ss.light[k]);
      out.shadow_ray[k] = l.shadows;
      out.lit[k] = true;
      const Vec3 half = (l.direction - dir).normalized();
      const double spec = (shininess + 2) / 8 * std::pow(std::max(0.0, n.dot(half)), shininess);
      out.light[k] = l.intensity * ndl * (diffuse * albedo + spec * specular_colour);
    }
    return out;
  }

  Vec3 finish(const Prepared& p) const {
    Vec3 c = (1 - o_.ambient_occlusion * double(p.occluded)) * p.ambient;
    for (std::size_t k = 0; k < lights_.size(); ++k)
      if (p.lit[k] && !p.shadowed[k]) c += p.light[k];
    return c;
  }

  /// The base colour at a hit: the factor, times the base colour texture (sRGB, bilinear, repeated)
  /// at the interpolated UV, times the vertex colour; linear.
  Vec3 base_color(const Part& part, const std::array<int, 3>& tri, double u, double v) const {
    const Material& m = part.material;
    Vec3 c(m.base_color.r, m.base_color.g, m.base_color.b);
    const TriangleMesh& mesh = part.mesh;
    auto lerp = [&](const auto& values) {
      return (1 - u - v) * values[std::size_t(tri[0])] + u * values[std::size_t(tri[1])] +
             v * values[std::size_t(tri[2])];
    };
    if (!mesh.colors.empty()) {
      const Color &x = mesh.colors[std::size_t(tri[0])], &y = mesh.colors[std::size_t(tri[1])],
                  &z = mesh.colors[std::size_t(tri[2])];
      c = c.cwiseProduct((1 - u - v) * Vec3(x.r, x.g, x.b) + u * Vec3(y.r, y.g, y.b) +
                         v * Vec3(z.r, z.g, z.b));
    }
    const TextureRef& t = m.base_color_texture;
    if (!t || std::size_t(t.texture) >= textures_.size()) return c;
    const Image& img = textures_[std::size_t(t.texture)];
    const std::vector<Vec2>* uvs = t.texcoord == 0 ? &mesh.uvs
                                   : std::size_t(t.texcoord) <= mesh.more_uvs.size()
                                       ? &mesh.more_uvs[std::size_t(t.texcoord) - 1]
                                       : nullptr;
    if (img.rgba.empty() || !uvs || uvs->size() != mesh.positions.size()) return c;
    const Vec2 uv = lerp(*uvs);
    const double x = uv.x() * img.width - 0.5, y = uv.y() * img.height - 0.5;
    const double fx = std::floor(x), fy = std::floor(y);
    Vec3 texel = Vec3::Zero();
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        const double w = (dx ? x - fx : 1 - (x - fx)) * (dy ? y - fy : 1 - (y - fy));
        const auto wrap = [](long i, int n) { return std::size_t(((i % n) + n) % n); };
        const std::size_t i = wrap(long(fx) + dx, img.width), j = wrap(long(fy) + dy, img.height);
        const std::uint8_t* px = &img.rgba[(j * std::size_t(img.width) + i) * 4];
        for (int k = 0; k < 3; ++k) texel[k] += w * srgb_to_linear_8bit(px[k]);
      }
    return c.cwiseProduct(texel);
  }

  struct Image {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba;
  };
  static double srgb_to_linear_8bit(std::uint8_t v) {
    static const std::array<double, 256> table = [] {
      std::array<double, 256> t{};
      for (int i = 0; i < 256; ++i) t[std::size_t(i)] = srgb_to_linear(i / 255.0, 0, 0).r;
      return t;
    }();
    return table[v];
  }

  const Assembly& a_;
  std::vector<Image> textures_;
  StillOptions o_;
  Device device_;
  Scene scene_;
  std::vector<const Part*> geometry_part_;
  std::vector<CameraLight> lights_;
  int strata_ = 1;              ///< n: a pixel's samples on an n × n grid
  std::array<int, 5> steps_{};  ///< the occlusion's and each light's step through the strata
  std::size_t triangles_ = 0;
  double scale_ = 1;
  Vec3 forward_;                           ///< the camera's
  Vec3 true_up_;                           ///< the camera's
  std::optional<CameraRays> camera_rays_;  ///< for the image being rendered
  Vec3 up_;                                ///< the scene's up, unit: the ground's normal
  double near_ = 0, far_ = 0;              ///< the assembly's view depths, for the depth cue
  double ground_height_ = 0;               ///< the ground's, along up_
  std::pair<Vec3, Vec3> ground_axes_;      ///< across the ground, for its areas
  std::array<Area, 4> shadow_areas_;       ///< per light: where the assembly's shadow can fall
  Area occlusion_area_;                    ///< where the ground's occlusion rays can meet the assembly
  std::vector<float> ink_;                 ///< the outline's coverage per pixel (empty: no outline)
};

}  // namespace

RgbaImage render_still(const Assembly& assembly, const StillOptions& options, StillStats* stats,
                       Progress* progress) {
  const int w = options.width ? options.width : assembly.image.width;
  const int h = options.height ? options.height : assembly.image.height;
  if (w < 1 || h < 1 || w > 16384 || h > 16384)
    throw InputError("", "size", "width and height in [1, 16384] expected");
  if (options.spp < 1 || options.spp > 4096)
    throw InputError("", "spp", "samples per pixel in [1, 4096] expected");
  const Look& look = options.look;
  if (!(look.outline_px >= 0 && look.outline_px <= kMaxOutlinePx))
    throw InputError("", "outline",
                     "a line width in [0, " + std::to_string(int(kMaxOutlinePx)) + "] pixels expected");
  if (!(look.crease_deg >= 0 && look.crease_deg <= 180))
    throw InputError("", "crease_deg", "an angle in [0, 180] degrees expected");
  if (!(look.depth_cue >= 0 && look.depth_cue <= 1))
    throw InputError("", "depth_cue", "a strength in [0, 1] expected");
  if (!(look.ground >= 0 && look.ground <= 1))
    throw InputError("", "ground", "a darkness in [0, 1] expected");
  Renderer r(assembly, options);
  return r.render(stats, progress);
}

}  // namespace serpentine
