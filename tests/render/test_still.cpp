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
  const RgbaImage reference = render_still(a, o);
  o.spp = 16;
  const RgbaImage stratified = render_still(a, o);
  o.stratified = false;
  const RgbaImage independent = render_still(a, o);
  const double e_strat = rms_where_smooth(stratified, reference),
               e_indep = rms_where_smooth(independent, reference);
  EXPECT_LT(e_strat, 0.85 * e_indep) << "stratified " << e_strat << ", independent " << e_indep;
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
  a.camera.position = {0, 0, 5};
  a.camera.look_at = {0, 0, 0};
  a.camera.up = {0, 1, 0};
  a.camera.fov_deg = 30;
  a.image = {64, 64};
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

TEST(Still, GoldenCoaxialCable) {
  // The built-in demo's layers on a small grid, rendered small, through the glTF as written.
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
  const RgbaImage img = render_still(written, o);
  const std::filesystem::path golden =
      std::filesystem::path(SERPENTINE_SOURCE_DIR) / "tests/render/golden/coax_160x120.png";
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

}  // namespace
}  // namespace serpentine
