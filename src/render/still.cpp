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
#include <stdexcept>
#include <string>
#include <utility>

#include "serpentine/core/error.h"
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

/// The samples of one camera sample for the shading: the occlusion ray's and each light's.
struct ShadeSample {
  Vec2 occlusion;
  std::array<Vec2, 4> light;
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

class Renderer {
 public:
  Renderer(const Assembly& a, const StillOptions& o) : a_(a), o_(o) {
    scene_.handle = rtcNewScene(device_.handle);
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
  void shade_pixel(RgbaImage& img, const ImageSize& size, int x, int y, std::uint64_t& rays) const {
    Rng rng((std::uint64_t(o_.seed) << 32) ^
            (std::uint64_t(y) * std::uint64_t(size.width) + std::uint64_t(x)));
    const int n = strata_;
    std::array<Vec2, 5> shift;  // the occlusion's and each light's rotation of the strata
    for (Vec2& v : shift) v = {rng.uniform(), rng.uniform()};
    const std::array<int, 5>& steps = steps_;
    Vec3 sum = Vec3::Zero();
    double alpha = 0;
    for (int s = 0; s < o_.spp; ++s) {
      // Stratified: sample s in cell (s mod n, s div n) of an n x n grid over the pixel.
      const double jx = (s % n + rng.uniform()) / n, jy = ((s / n) % n + rng.uniform()) / n;
      const Vec3 dir = a_.camera.ray_direction({x + jx, y + jy}, size).normalized();
      // Front to back through transparent surfaces: each adds its colour by its alpha.
      double tnear = 0, transmitted = 1;
      for (int layer = 0; layer < kMaxLayers && transmitted > 0.004; ++layer) {
        RTCRayHit rh{};
        rh.ray = make_ray(a_.camera.position, dir, tnear, 1e30);
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        rtcIntersect1(scene_.handle, &ctx, &rh);
        ++rays;
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;
        const double a = std::clamp(geometry_part_[rh.hit.geomID]->material.base_color.a, 0.0, 1.0);
        ShadeSample ss;
        auto sample = [&](std::size_t k) {
          return o_.stratified ? stratified(s, n, steps[k], shift[k], rng)
                               : Vec2(rng.uniform(), rng.uniform());
        };
        ss.occlusion = sample(0);
        for (std::size_t k = 0; k < ss.light.size(); ++k) ss.light[k] = sample(k + 1);
        sum += transmitted * a * shade(rh, dir, ss, rays);
        alpha += transmitted * a;
        transmitted *= 1 - a;
        tnear = double(rh.ray.tfar) + 1e-5 * scale_;
      }
    }
    sum /= o_.spp;
    alpha /= o_.spp;
    std::uint8_t* px = img.at(x, y);
    if (o_.background) {
      const Vec3 bg(o_.background->r, o_.background->g, o_.background->b);
      const Vec3 c = sum + (1 - alpha) * bg;
      for (int k = 0; k < 3; ++k) px[k] = std::uint8_t(std::lround(255 * to_srgb(c[k])));
      px[3] = 255;
    } else {
      for (int k = 0; k < 3; ++k)
        px[k] = std::uint8_t(std::lround(255 * to_srgb(alpha > 0 ? sum[k] / alpha : 0)));
      px[3] = std::uint8_t(std::lround(255 * alpha));
    }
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

  /// Linear radiance of a hit: ambient (with occlusion) plus diffuse and a soft highlight per light.
  Vec3 shade(const RTCRayHit& rh, const Vec3& dir, const ShadeSample& ss, std::uint64_t& rays) const {
    const Part& part = *geometry_part_[rh.hit.geomID];
    const auto& tri = part.mesh.triangles[rh.hit.primID];
    const double u = rh.hit.u, v = rh.hit.v;
    const Vec3 p = a_.camera.position + double(rh.ray.tfar) * dir;
    Vec3 n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    if (!part.mesh.normals.empty())
      n = (1 - u - v) * part.mesh.normals[std::size_t(tri[0])] + u * part.mesh.normals[std::size_t(tri[1])] +
          v * part.mesh.normals[std::size_t(tri[2])];
    n.normalize();
    if (n.dot(dir) > 0) n = -n;
    // Secondary rays leave along the geometric normal: in concave places the interpolated normal
    // can point into the surface, and rays leaving along it shadow their own triangle (speckles).
    Vec3 ng = Vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z).normalized();
    if (ng.dot(dir) > 0) ng = -ng;
    const Vec3 origin = p + 1e-4 * scale_ * ng;
    const Material& m = part.material;
    const Vec3 albedo = base_color(part, tri, u, v);
    double ao = 1;
    if (o_.ambient_occlusion > 0)
      ao = 1 -
           o_.ambient_occlusion * occluded(origin, cosine_hemisphere(n, ss.occlusion), 0.08 * scale_, rays);
    // Ambient from a sky above and a darker ground below the camera's up, occluded.
    const double sky = 0.5 + 0.5 * n.dot(a_.camera.true_up());
    Vec3 c = (0.18 + 0.14 * sky) * ao * albedo;
    // Metals keep part of the diffuse term: with no environment to reflect they would go flat.
    const double diffuse = 1 - 0.6 * m.metallic;
    const double shininess = 8 + 160 * (1 - m.roughness) * (1 - m.roughness);
    const Vec3 specular_colour = (1 - m.metallic) * Vec3::Constant(0.04) + m.metallic * albedo;
    for (std::size_t k = 0; k < lights_.size(); ++k) {
      const CameraLight& l = lights_[k];
      const double ndl = n.dot(l.direction);
      if (ndl <= 0) continue;
      // A light of some size: its shadow ray aims at a point of its disc, so shadow edges are soft.
      const Vec3 towards =
          in_cone(l.direction, deg_to_rad(o_.light_radius_deg), ss.light[k % ss.light.size()]);
      if (l.shadows && occluded(origin, towards, 1e30, rays)) continue;
      const Vec3 half = (l.direction - dir).normalized();
      const double spec = (shininess + 2) / 8 * std::pow(std::max(0.0, n.dot(half)), shininess);
      c += l.intensity * ndl * (diffuse * albedo + spec * specular_colour);
    }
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
  Renderer r(assembly, options);
  return r.render(stats, progress);
}

}  // namespace serpentine
