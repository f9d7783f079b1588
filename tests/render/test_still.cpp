// SPDX-License-Identifier: GPL-3.0-or-later
// Stills: a sphere's silhouette against its analytic projected area, determinism whatever the
// number of threads, and a golden image compared with a tolerance (regenerate with
// SERPENTINE_UPDATE_GOLDEN=1).
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "serpentine/core/error.h"
#include "serpentine/exporters/gltf.h"
#include "serpentine/exporters/png.h"
#include "serpentine/model/assembly.h"
#include "serpentine/render/still.h"

namespace serpentine {
namespace {

/// A UV sphere of `radius` at `centre`: `rings` x `segments`, outward normals.
TriangleMesh sphere(const Vec3& centre, double radius, int rings, int segments) {
  TriangleMesh m;
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j <= segments; ++j) {
      const double th = kPi * i / rings, ph = 2 * kPi * j / segments;
      const Vec3 n(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      m.positions.push_back(centre + radius * n);
      m.normals.push_back(n);
    }
  auto id = [&](int i, int j) { return i * (segments + 1) + j; };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

/// Points `a`'s camera from `eye` at `at` with `up` and a vertical field of view of `fov_deg`, for
/// a picture of `image`.
void look_from(Assembly& a, const Vec3& eye, const Vec3& at, const Vec3& up, double fov_deg,
               ImageSize image) {
  a.camera.position = eye;
  a.camera.look_at = at;
  a.camera.up = up;
  a.camera.fov_deg = fov_deg;
  a.image = image;
}

Assembly sphere_scene(double radius, double distance) {
  Assembly a;
  Part part;
  part.name = "sphere";
  part.material.name = "grey";
  part.mesh = sphere({0, 0, 0}, radius, 256, 512);
  part.material.base_color = {0.5, 0.5, 0.5, 1};
  part.material.roughness = 0.5;
  a.parts.push_back(part);
  a.camera.position = {0, 0, distance};
  a.camera.look_at = {0, 0, 0};
  a.camera.fov_deg = 40;
  a.image = {200, 160};
  return a;
}

double coverage(const RgbaImage& img) {
  double sum = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) sum += img.at(x, y)[3] / 255.0;
  return sum;
}

TEST(Still, SphereSilhouetteHasTheAnalyticArea) {
  const double r = 30, d = 200;
  const Assembly a = sphere_scene(r, d);
  StillOptions o;
  o.spp = 16;
  o.background.reset();  // transparent: alpha is the coverage
  const RgbaImage img = render_still(a, o);
  // A sphere on the optical axis projects to a disc of angular radius asin(r/d).
  const double focal = a.image.height / (2 * std::tan(deg_to_rad(a.camera.fov_deg) / 2));
  const double px_radius = focal * std::tan(std::asin(r / d));
  const double area = kPi * px_radius * px_radius;
  EXPECT_NEAR(coverage(img), area, 0.01 * area);
  // Centre pixel opaque and lit, corner pixel empty.
  EXPECT_EQ(img.at(100, 80)[3], 255);
  EXPECT_GT(img.at(100, 80)[0], 40);
  EXPECT_EQ(img.at(0, 0)[3], 0);
}

TEST(Still, DeterministicWhateverTheThreadCount) {
  const Assembly a = sphere_scene(30, 200);
  StillOptions o;
  o.spp = 4;
  o.seed = 7;
  const RgbaImage many = render_still(a, o);
  RgbaImage one;
  {
    tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
    one = render_still(a, o);
  }
  EXPECT_EQ(one.pixels, many.pixels);
  o.seed = 8;
  EXPECT_NE(render_still(a, o).pixels, many.pixels) << "the seed must matter";
}

/// A flat cap face seen face on (a square facing the camera) with a post standing on it: its
/// ambient occlusion and its soft shadow fall on the flat face, where grain shows.
Assembly cap_face_scene() {
  Assembly a;
  Part face;
  face.name = "face";
  face.material.base_color = {0.8, 0.75, 0.7, 1};
  face.mesh.positions = {{-50, -50, 0}, {50, -50, 0}, {50, 50, 0}, {-50, 50, 0}};
  face.mesh.normals.assign(4, {0, 0, 1});
  face.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  a.parts.push_back(face);
  Part post;
  post.name = "post";
  post.material.base_color = {0.6, 0.6, 0.65, 1};
  post.mesh = sphere({0, 0, 8}, 10, 32, 64);
  a.parts.push_back(post);
  a.camera.position = {0, -20, 160};
  a.camera.look_at = {0, 0, 0};
  a.camera.fov_deg = 40;
  a.image = {96, 72};
  return a;
}

/// Root mean square difference of two images' colour channels, in 8-bit levels, over the pixels
/// where `reference` is smooth (its 3 × 3 neighbourhood within 6 levels): grain, not edges.
double rms_where_smooth(const RgbaImage& a, const RgbaImage& reference) {
  double sum = 0;
  std::size_t n = 0;
  for (int y = 1; y + 1 < reference.height; ++y)
    for (int x = 1; x + 1 < reference.width; ++x) {
      int lo = 255, hi = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int v = reference.at(x + dx, y + dy)[1];
          lo = std::min(lo, v), hi = std::max(hi, v);
        }
      if (hi - lo > 6 || reference.at(x, y)[1] > 250) continue;  // an edge, or the background
      for (int c = 0; c < 3; ++c) {
        const double d = double(a.at(x, y)[c]) - double(reference.at(x, y)[c]);
        sum += d * d, ++n;
      }
    }
  return n ? std::sqrt(sum / double(n)) : 0.0;
}

// Stratified occlusion and shadow rays (docs/architecture.md, "Lights") leave less grain on a flat
// cap face at 16 samples per pixel than independent ones at the same number of rays, measured
// against a 1024-sample render of the same picture.
TEST(Still, StratifiedShadingIsSmootherAtTheSameSamples) {
  const Assembly a = cap_face_scene();
  StillOptions o;
  o.spp = 1024;
  o.seed = 2;  // a reference drawn apart from both renders (with one seed it shares their first rays)
  const RgbaImage reference = render_still(a, o);
  o.seed = 1;
  o.spp = 16;
  const RgbaImage stratified = render_still(a, o);
  o.stratified = false;
  const RgbaImage independent = render_still(a, o);
  const double e_strat = rms_where_smooth(stratified, reference),
               e_indep = rms_where_smooth(independent, reference);
  // Measured against a reference of its own seed: stratified 0.35 levels, independent 0.41 (the
  // rays traced in packets, each sample with its own random stream; 0.36 and 0.50 when one stream
  // ran through a pixel's samples). With one seed for the reference too, the renders shared its
  // first rays and looked better than they were.
  EXPECT_LT(e_strat, 0.9 * e_indep) << "stratified " << e_strat << ", independent " << e_indep;
  EXPECT_LT(e_strat, 0.45) << "the stratified grain at 16 samples (measured 0.35 levels)";
  std::printf("grain on the flat face at 16 spp: stratified %.2f, independent %.2f levels\n", e_strat,
              e_indep);
  EXPECT_LT(e_strat, 3.0);  // levels of 255
}

// A quad facing the camera textured with a 2x1 image, red left and blue right: the still shows the
// texture where its UVs put it (left half red, right half blue), not the material's white factor.
TEST(Still, BaseColourTexturesShowWhereTheirUvsPutThem) {
  RgbaImage tex;
  tex.width = 2, tex.height = 1;
  tex.pixels = {255, 0, 0, 255, 0, 0, 255, 255};
  Assembly a;
  a.textures.push_back({"two", "image/png", encode_png(tex)});
  Part quad;
  quad.name = "quad";
  quad.mesh.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  quad.mesh.uvs = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
  quad.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  compute_vertex_normals(quad.mesh);
  quad.material.base_color = {1, 1, 1, 1};
  quad.material.base_color_texture.texture = 0;
  a.parts.push_back(quad);
  look_from(a, {0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 30, {64, 64});
  StillOptions o;
  o.spp = 1;
  const RgbaImage img = render_still(a, o);
  RgbaImage copy = img;
  const std::uint8_t* left = copy.at(20, 32);   // u = 0.25: the red texel's centre
  const std::uint8_t* right = copy.at(43, 32);  // u = 0.75: the blue one's
  EXPECT_GT(left[0], 3 * left[2]) << "left: " << int(left[0]) << " " << int(left[1]) << " " << int(left[2]);
  EXPECT_GT(right[2], 3 * right[0]) << "right: " << int(right[0]) << " " << int(right[1]) << " "
                                    << int(right[2]);
}

TEST(Still, RejectsBadOptions) {
  const Assembly a = sphere_scene(30, 200);
  StillOptions o;
  o.spp = 0;
  EXPECT_THROW(render_still(a, o), InputError);
  o.spp = 1;
  o.width = -3;
  EXPECT_THROW(render_still(a, o), InputError);
}

/// Over the pixels either image covers (not pure white background): the mean absolute difference
/// per channel, and the fraction off by more than 8 levels in some channel.
std::pair<double, double> compare(const RgbaImage& a, const RgbaImage& b) {
  double sum = 0;
  std::size_t off = 0, covered = 0;
  auto white = [](const std::uint8_t* p) { return p[0] == 255 && p[1] == 255 && p[2] == 255; };
  for (std::size_t i = 0; i < a.pixels.size(); i += 4) {
    if (white(&a.pixels[i]) && white(&b.pixels[i])) continue;
    ++covered;
    int worst = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      const int d = std::abs(int(a.pixels[i + k]) - int(b.pixels[i + k]));
      sum += d;
      worst = std::max(worst, d);
    }
    off += worst > 8;
  }
  return {sum / double(3 * std::max<std::size_t>(covered, 1)),
          double(off) / double(std::max<std::size_t>(covered, 1))};
}

/// Writes `img` as NAME.png into $SERPENTINE_TEST_OUT when it is set, to look at.
void keep(const RgbaImage& img, const std::string& name) {
  if (const char* dir = std::getenv("SERPENTINE_TEST_OUT"))
    std::ofstream(std::filesystem::path(dir) / (name + ".png"), std::ios::binary) << encode_png(img);
}

/// The linear value of an 8-bit sRGB level.
double linear(std::uint8_t level) { return srgb_to_linear(level / 255.0, 0, 0).r; }

/// The pixel radius of the disc a sphere of `radius` at `distance` straight ahead projects to.
double projected_radius(const Assembly& a, double radius, double distance) {
  const double focal = a.image.height / 2.0 / std::tan(deg_to_rad(a.camera.fov_deg) / 2);
  return focal * std::tan(std::asin(radius / distance));
}

// Outlines (docs/architecture.md, "Looks"): on a smooth sphere the ink lies in a ring at the
// analytic silhouette, as wide as asked, all the way round, and nowhere inside (no crease).
TEST(Still, OutlinesTraceTheSilhouetteOfASphere) {
  const Assembly a = sphere_scene(30, 200);
  StillOptions o;
  o.spp = 4;
  const RgbaImage plain = render_still(a, o);
  o.look.outline_px = 2;
  const RgbaImage inked = render_still(a, o);
  keep(inked, "outline_sphere");
  const double cx = a.image.width / 2.0, cy = a.image.height / 2.0, R = projected_radius(a, 30, 200);
  std::size_t ink = 0, stray = 0;
  for (int y = 0; y < a.image.height; ++y)
    for (int x = 0; x < a.image.width; ++x) {
      const bool dark = inked.at(x, y)[1] + 40 < plain.at(x, y)[1] || inked.at(x, y)[1] < 60;
      if (!dark) continue;
      ++ink;
      const double r = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
      // The line is centred on the silhouette: 1 px either side, and a pixel for the falloff.
      if (r < R - 2.5 || r > R + 2.5) ++stray;
    }
  EXPECT_EQ(stray, 0u) << "inked pixels away from the silhouette (radius " << R << ")";
  // All round: at every degree a pixel within a pixel of the silhouette is mostly ink.
  int gaps = 0;
  for (int deg = 0; deg < 360; ++deg) {
    const double t = deg_to_rad(deg);
    int darkest = 255;
    for (const double dr : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
      const int x = int(std::floor(cx + (R + dr) * std::cos(t))),
                y = int(std::floor(cy + (R + dr) * std::sin(t)));
      darkest = std::min<int>(darkest, inked.at(x, y)[1]);
    }
    gaps += darkest > 110;  // two-thirds covered at least, at any slope of the line
  }
  EXPECT_EQ(gaps, 0);
  // And about as much ink as a ring 2 px wide: 2·2πR pixels, give or take the falloff.
  EXPECT_GT(double(ink), 0.8 * 2 * 2 * kPi * R);
  EXPECT_LT(double(ink), 1.6 * 2 * 2 * kPi * R);
}

/// A unit cube of side `side` at the origin with split (flat) normals: 24 vertices.
TriangleMesh cube(double side) {
  TriangleMesh m;
  const double h = side / 2;
  for (int axis = 0; axis < 3; ++axis)
    for (const double sign : {-1.0, 1.0}) {
      Vec3 n = Vec3::Zero();
      n[axis] = sign;
      const Vec3 u = Vec3::Unit((axis + 1) % 3), v = Vec3::Unit((axis + 2) % 3);
      const int base = int(m.positions.size());
      for (const auto& [a, b] : {std::pair{-1, -1}, std::pair{1, -1}, std::pair{1, 1}, std::pair{-1, 1}}) {
        m.positions.push_back(h * n + h * a * u + h * b * v);
        m.normals.push_back(n);
      }
      if (sign > 0)
        m.triangles.push_back({base, base + 1, base + 2}), m.triangles.push_back({base, base + 2, base + 3});
      else
        m.triangles.push_back({base, base + 2, base + 1}), m.triangles.push_back({base, base + 3, base + 2});
    }
  return m;
}

// A cube seen along its diagonal shows a hexagon with three creases from the middle corner to
// alternate corners of the hexagon, each as long as the projected edge: lines on them with the
// default crease angle, none with crease_deg 180 (silhouettes only), and none inside the faces.
TEST(Still, OutlinesDrawCreasesAtTheirAngle) {
  Assembly a;
  Part part;
  part.name = "cube";
  part.material.base_color = {0.7, 0.7, 0.7, 1};
  part.mesh = cube(60);
  a.parts.push_back(part);
  look_from(a, Vec3(1, 1, 1).normalized() * 300, {0, 0, 0}, {0, 0, 1}, 30, {200, 200});
  StillOptions o;
  o.spp = 4;
  o.look.outline_px = 2;
  const ImageSize size = a.image;
  const Vec2 centre = a.camera.project({30, 30, 30}, size);  // the corner facing the eye
  // The three creases end at the corners one edge away from it.
  const std::array<Vec2, 3> ends = {a.camera.project({-30, 30, 30}, size),
                                    a.camera.project({30, -30, 30}, size),
                                    a.camera.project({30, 30, -30}, size)};
  auto distance_to_creases = [&](const Vec2& p) {
    double best = 1e9;
    for (const Vec2& e : ends) {
      const Vec2 d = e - centre;
      const double t = std::clamp((p - centre).dot(d) / d.squaredNorm(), 0.0, 1.0);
      best = std::min(best, (p - (centre + t * d)).norm());
    }
    return best;
  };
  o.look.outline_px = 0;
  const RgbaImage plain = render_still(a, o);
  o.look.outline_px = 2;
  auto interior_ink = [&](double crease_deg, std::size_t* off_crease) {
    o.look.crease_deg = crease_deg;
    const RgbaImage img = render_still(a, o);
    keep(img, "outline_cube_" + std::to_string(int(crease_deg)));
    std::size_t on = 0;
    *off_crease = 0;
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        const Vec2 p(x + 0.5, y + 0.5);
        if ((p - centre).norm() > 0.6 * (ends[0] - centre).norm()) continue;  // inside, off the rim
        if (img.at(x, y)[1] + 40 > plain.at(x, y)[1]) continue;               // not inked
        const bool near = distance_to_creases(p) < 2.5;
        (near ? on : *off_crease) += 1;
      }
    return on;
  };
  std::size_t off = 0;
  const std::size_t with = interior_ink(45, &off);
  EXPECT_EQ(off, 0u) << "ink inside the faces";
  const double length = 0.6 * (ends[0] - centre).norm();  // the creases within the region counted
  EXPECT_GT(double(with), 3 * length * 1.0) << "the three creases, a pixel wide at least";
  const std::size_t without = interior_ink(180, &off);
  EXPECT_LT(double(without), 0.05 * double(with));
}

// Depth cueing: three equal spheres one behind another, side by side in the picture. Over white,
// a surface's difference from the background is kept by 1 - f, f = depth_cue times its share of
// the assembly's depth range (nearest vertex to farthest): 1 for the nearest sphere's front, and
// exactly that for the others', since the same seed draws the same rays.
TEST(Still, DepthCueFadesWithTheShareOfDepth) {
  Assembly a;
  const double r = 10;
  const std::array<double, 3> depth = {100, 160, 220};
  const std::array<double, 3> across = {-28, 0, 28};
  for (int i = 0; i < 3; ++i) {
    Part p;
    p.name = "sphere" + std::to_string(i);
    p.material.base_color = {0.3, 0.3, 0.3, 1};
    p.mesh =
        sphere({across[std::size_t(i)] * depth[std::size_t(i)] / 100, 0, -depth[std::size_t(i)]}, r, 64, 128);
    a.parts.push_back(p);
  }
  a.camera.position = {0, 0, 0};
  a.camera.look_at = {0, 0, -1};
  a.camera.fov_deg = 40;
  a.image = {240, 80};
  StillOptions o;
  o.spp = 4;
  o.ambient_occlusion = 0;
  const RgbaImage plain = render_still(a, o);
  o.look.depth_cue = 0.8;
  const RgbaImage cued = render_still(a, o);
  const double near = depth[0] - r, far = depth[2] + r;
  for (int i = 0; i < 3; ++i) {
    // The pixel at each sphere's centre: its front point, at view depth depth - r.
    const Vec2 px = a.camera.project(
        {across[std::size_t(i)] * depth[std::size_t(i)] / 100, 0, -depth[std::size_t(i)] + r}, a.image);
    const int x = int(px.x()), y = int(px.y());
    const double kept = (1 - linear(cued.at(x, y)[1])) / (1 - linear(plain.at(x, y)[1]));
    const double want = 1 - 0.8 * ((depth[std::size_t(i)] - r) - near) / (far - near);
    EXPECT_NEAR(kept, want, 0.03) << "sphere " << i;
  }
  // The background is untouched.
  EXPECT_EQ(cued.at(2, 2)[1], 255);
}

// The ground catches only shadows: a sphere resting on it, the key and fill lights' shadows fall
// where the analytic shadow of a sphere by a directional light does (points of the ground whose
// ray toward the light passes within the radius of the centre). Deep in the key's shadow alone the
// ground is as dark as the key's share of the shadow-casting lights' light on it times `ground`;
// out of both shadows and of contact it is the background. With no ground, all is background.
TEST(Still, GroundCatchesTheAnalyticShadow) {
  Assembly a;
  const double r = 20;
  Part p;
  p.name = "ball";
  p.material.base_color = {0.5, 0.5, 0.5, 1};
  p.mesh = sphere({0, 0, r}, r, 96, 192);
  a.parts.push_back(p);
  look_from(a, {0, -260, 150}, {0, 0, 0}, {0, 0, 1}, 28, {160, 120});
  StillOptions o;
  o.spp = 16;
  o.light_radius_deg = 0;  // hard shadows: the analytic edge
  const RgbaImage none = render_still(a, o);
  o.look.ground = 0.6;
  const RgbaImage img = render_still(a, o);
  keep(img, "ground_ball");
  const std::vector<CameraLight> lights = camera_lights(a.camera);
  const Vec3 up = a.camera.up.normalized(), centre(0, 0, r);
  const double ground = (centre - Vec3(0, 0, r)).dot(up);  // the lowest vertex, along up
  double all = 0;
  for (const CameraLight& l : lights)
    if (l.shadows) all += l.intensity * std::max(0.0, up.dot(l.direction));
  auto in_shadow = [&](const CameraLight& l, const Vec3& q, double margin) {
    const Vec3 to = centre - q;
    return to.dot(l.direction) > 0 && to.cross(l.direction).norm() < margin * r;
  };
  int checked_shadow = 0, checked_lit = 0;
  for (int y = 0; y < a.image.height; ++y)
    for (int x = 0; x < a.image.width; ++x) {
      EXPECT_EQ(none.at(x, y)[1] == 255, none.at(x, y)[0] == 255);
      const Vec3 d = a.camera.ray_direction({x + 0.5, y + 0.5}, a.image).normalized();
      // Background pixels only: the ray misses the sphere.
      const Vec3 oc = a.camera.position - centre;
      const double b = oc.dot(d), disc = b * b - (oc.squaredNorm() - 1.05 * 1.05 * r * r);
      if (disc > 0) continue;
      EXPECT_EQ(none.at(x, y)[1], 255);
      if (d.dot(up) >= 0) continue;  // above the horizon: no ground
      const double t = (ground - a.camera.position.dot(up)) / d.dot(up);
      const Vec3 q = a.camera.position + t * d;
      if ((q - Vec3(0, 0, 0)).norm() < 0.9 * r) continue;  // contact occlusion
      const double darkness = 1 - linear(img.at(x, y)[1]);
      const CameraLight &key = lights[0], &fill = lights[1];
      if (in_shadow(key, q, 0.8) && !in_shadow(fill, q, 1.2)) {
        const double share = key.intensity * std::max(0.0, up.dot(key.direction)) / all;
        EXPECT_NEAR(darkness, 0.6 * share, 0.04) << x << "," << y;
        ++checked_shadow;
      } else if (!in_shadow(key, q, 1.2) && !in_shadow(fill, q, 1.2) &&
                 (q - Vec3(0, 0, 0)).norm() > 2.5 * r) {
        EXPECT_LT(darkness, 0.01) << x << "," << y;
        ++checked_lit;
      }
    }
  EXPECT_GT(checked_shadow, 50);
  EXPECT_GT(checked_lit, 1000);
}

/// One golden image: the coaxial cable with a look.
struct Golden {
  const char* name;
  Look look;
};

class GoldenStill : public ::testing::TestWithParam<Golden> {};

// The built-in demo's layers on a small grid, rendered small through the glTF as written, plain
// and with each look (docs/architecture.md, "Looks"), against the images in tests/render/golden.
TEST_P(GoldenStill, CoaxialCableMatchesItsGoldenImage) {
  const Scene s = parse_scene(
      R"({"curve": {"box": [25, 18, 135, 102], "grid": [3, 3], "start": [25, 18], "end": [135, 102],
      "depth": {"spacing": "uniform", "change": 500, "offset": 150}},
    "image": {"width": 160, "height": 120},
    "layers": [{"name": "jacket", "radius": 7, "color": "#2f3440"}, {"name": "shield", "radius": 6, "color": "#b9bcc4", "metallic": 0.9},
               {"name": "copper", "radius": 3, "color": "#c8783c", "metallic": 1}],
    "sections": [{"length": 1, "cap": {"tilt_deg": 60}}, {"length": 1, "cap": {"tilt_deg": 60}}, {"length": 1}],
    "tube": {"segments": 24}})",
      "golden.json");
  const Assembly written =
      read_gltf_bytes(write_glb(make_tube_assembly(s, make_scene_curve(s)).assembly), "golden.glb");
  StillOptions o;
  o.width = 160, o.height = 120, o.spp = 4;
  o.look = GetParam().look;
  const RgbaImage img = render_still(written, o);
  const std::filesystem::path golden = std::filesystem::path(SERPENTINE_SOURCE_DIR) / "tests/render/golden" /
                                       (std::string(GetParam().name) + ".png");
  if (std::getenv("SERPENTINE_UPDATE_GOLDEN")) {
    std::ofstream(golden, std::ios::binary) << encode_png(img);
    GTEST_SKIP() << "golden image written to " << golden;
  }
  std::ifstream in(golden, std::ios::binary);
  ASSERT_TRUE(in) << golden << " is missing: run with SERPENTINE_UPDATE_GOLDEN=1";
  std::ostringstream bytes;
  bytes << in.rdbuf();
  const RgbaImage want = decode_png(bytes.str(), golden.string());
  ASSERT_EQ(want.width, img.width);
  ASSERT_EQ(want.height, img.height);
  const auto [mean, off] = compare(img, want);
  EXPECT_LT(mean, 1.0) << "mean absolute difference per channel";
  EXPECT_LT(off, 0.02) << "fraction of covered pixels off by more than 8 levels";
  // And the picture is not empty: the cable covers part of it.
  std::size_t dark = 0;
  for (std::size_t i = 0; i < img.pixels.size(); i += 4) dark += img.pixels[i] < 200;
  EXPECT_GT(dark, img.pixels.size() / 4 / 50);
}

Look outlined() {
  Look l;
  l.outline_px = 1.5;
  return l;
}
Look depth_cued() {
  Look l;
  l.depth_cue = 0.7;
  return l;
}
Look grounded() {
  Look l;
  l.ground = 0.6;
  return l;
}
Look all_looks() {
  Look l = outlined();
  l.depth_cue = 0.5, l.ground = 0.5;
  return l;
}

INSTANTIATE_TEST_SUITE_P(Looks, GoldenStill,
                         ::testing::Values(Golden{"coax_160x120", Look{}},
                                           Golden{"coax_160x120_outline", outlined()},
                                           Golden{"coax_160x120_depth_cue", depth_cued()},
                                           Golden{"coax_160x120_ground", grounded()},
                                           Golden{"coax_160x120_all_looks", all_looks()}),
                         [](const ::testing::TestParamInfo<Golden>& p) { return std::string(p.param.name); });

}  // namespace
}  // namespace serpentine
