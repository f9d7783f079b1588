// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/volume/samples.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "serpentine/core/error.h"

namespace serpentine {
namespace {

Volume blank(std::array<int, 3> dims, Vec3 spacing, ScalarType type) {
  Volume v;
  v.geometry.dims = dims;
  v.geometry.spacing = spacing;
  v.type = type;
  v.values.assign(v.geometry.voxel_count(), 0.0f);
  return v;
}

// Fills labels[voxel] = label(world position) for every voxel, slices in parallel (`label` is a
// pure function of the position, so the result does not depend on the threads).
template <class F>
void paint(Volume& v, F&& label) {
  const auto& d = v.geometry.dims;
  tbb::parallel_for(0, d[2], [&](int k) {
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
        v.values[v.index(i, j, k)] = static_cast<float>(label(v.geometry.index_to_world(Vec3(i, j, k))));
  });
}

// The vessel's centreline: an S-bend rising through the block, parameter t in [0, 1].
Vec3 vessel_point(double t, const Vec3& extent) {
  return Vec3(extent.x() * (0.5 + 0.28 * std::sin(2 * kPi * t)),
              extent.y() * (0.5 + 0.22 * std::sin(kPi * t)), extent.z() * (0.08 + 0.84 * t));
}

// Whether `p` lies within `radius` of one of the centreline's 401 samples. The centreline rises
// steadily in z, so only the samples within `radius` of p's height are looked at (the same answer
// as all of them: 82 s at 256^3 became about a second).
bool near_vessel(const Vec3& p, const Vec3& extent, double radius) {
  constexpr int kSteps = 400;
  const double t0 = ((p.z() - radius) / extent.z() - 0.08) / 0.84,
               t1 = ((p.z() + radius) / extent.z() - 0.08) / 0.84;
  const int s0 = std::max(0, int(std::floor(t0 * kSteps)) - 1),
            s1 = std::min(kSteps, int(std::ceil(t1 * kSteps)) + 1);
  for (int s = s0; s <= s1; ++s)
    if ((p - vessel_point(double(s) / kSteps, extent)).norm() <= radius) return true;
  return false;
}

}  // namespace

const std::vector<std::string>& sample_names() {
  static const std::vector<std::string> names{"coax", "vessel", "lshape", "sphere", "layered-cube"};
  return names;
}

SampleVolume make_sample(const std::string& name, int size) {
  SampleVolume s;
  s.name = name;
  auto check_size = [&](int fallback) {
    if (size == 0) size = fallback;
    if (size < 16 || size > 512) throw InputError("command line", "--size", "16 to 512 voxels expected");
    return size;
  };
  if (name == "coax") {
    const int n = check_size(96);
    const double h = 0.5, radius = 0.2 * n * h;
    s.labels = blank({n / 2, n / 2, n}, Vec3(h, h, h), ScalarType::u8);
    const Vec3 axis((n / 2 - 1) * h / 2, (n / 2 - 1) * h / 2, 0);
    paint(s.labels, [&](const Vec3& p) {
      const double r = std::hypot(p.x() - axis.x(), p.y() - axis.y()) / radius;
      if (p.z() < 4 * h || p.z() > (n - 5) * h) return 0;
      return r <= 0.2 ? 1 : r <= 0.5 ? 2 : r <= 0.65 ? 3 : r <= 0.9 ? 4 : 0;
    });
    s.table = {{1, {"core", {0.85, 0.55, 0.2}}},
               {2, {"insulation", {0.9, 0.9, 0.85}}},
               {3, {"shield", {0.7, 0.7, 0.75}}},
               {4, {"jacket", {0.15, 0.15, 0.2}}}};
  } else if (name == "vessel") {
    const int n = check_size(80);
    const double h = 0.6;
    const std::array<int, 3> dims{n * 3 / 4, n * 3 / 4, n};
    const Vec3 extent((dims[0] - 1) * h, (dims[1] - 1) * h, (dims[2] - 1) * h);
    s.labels = blank(dims, Vec3(h, h, h), ScalarType::u8);
    Volume intensity = blank(dims, Vec3(h, h, h), ScalarType::i16);
    std::mt19937 rng(4242);
    std::normal_distribution<float> noise(0.0f, 15.0f);
    const double margin = 3 * h;
    paint(s.labels, [&](const Vec3& p) {
      const bool tissue = (p.array() >= margin).all() && (p.array() <= extent.array() - margin).all();
      if (!tissue) return 0;
      return near_vessel(p, extent, 3.0) ? 2 : 1;
    });
    for (std::size_t i = 0; i < intensity.values.size(); ++i) {
      const float label = s.labels.values[i];
      intensity.values[i] = label == 0 ? 0.0f : std::round((label == 2 ? 300.0f : 100.0f) + noise(rng));
    }
    s.intensity = std::move(intensity);
    s.table = {{1, {"tissue", {0.85, 0.6, 0.55}}}, {2, {"vessel", {0.75, 0.1, 0.1}}}};
  } else if (name == "lshape") {
    const int n = check_size(64);
    s.labels = blank({n, n, n / 2}, Vec3(1, 1, 1), ScalarType::u8);
    const double a = n * 0.1, b = n * 0.9, z0 = n * 0.1, z1 = n * 0.4;
    paint(s.labels, [&](const Vec3& p) {
      if (p.z() < z0 || p.z() > z1) return 0;
      // A thin bar along x and a thicker bar along y, meeting at a corner.
      const bool thin = p.x() >= a && p.x() <= b && p.y() >= a && p.y() <= a + n * 0.15;
      const bool thick = p.x() >= a && p.x() <= a + n * 0.3 && p.y() >= a && p.y() <= b;
      return thin || thick ? 1 : 0;
    });
    s.table = {{1, {"hexahedra", {0.3, 0.55, 0.8}}}};
  } else if (name == "sphere") {
    const int n = check_size(64);
    const Vec3 spacing(0.8, 1.0, 1.6);
    s.labels = blank({n, n * 4 / 5, n / 2}, spacing, ScalarType::u8);
    s.labels.geometry.direction =
        (Eigen::AngleAxisd(deg_to_rad(30), Vec3::UnitZ()) * Eigen::AngleAxisd(deg_to_rad(20), Vec3::UnitX()))
            .toRotationMatrix();
    s.labels.geometry.origin = Vec3(-12.5, 40.0, 7.25);
    const SphereTruth truth = sphere_truth(s);
    paint(s.labels, [&](const Vec3& p) { return (p - truth.centre).norm() <= truth.radius ? 1 : 0; });
    s.table = {{1, {"ball", {0.8, 0.3, 0.3}}}};
  } else if (name == "layered-cube") {
    const int n = check_size(64);
    s.labels = blank({n, n, n}, Vec3(1, 1, 1), ScalarType::u8);
    const double last = n - 1, centre = last / 2;
    paint(s.labels, [&](const Vec3& p) {
      const double depth = std::min({p.x(), p.y(), p.z(), last - p.x(), last - p.y(), last - p.z()});
      if ((p - Vec3::Constant(centre)).norm() <= 0.2 * n) return 3;
      return depth < 0.05 * n ? 0 : depth < 0.2 * n ? 1 : 2;
    });
    s.table = {
        {1, {"skin", {0.91, 0.78, 0.66}}}, {2, {"flesh", {0.72, 0.33, 0.3}}}, {3, {"core", {0.3, 0.5, 0.8}}}};
  } else {
    throw InputError("command line", "NAME",
                     fmt::format("one of {} expected, got '{}'", fmt::join(sample_names(), ", "), name));
  }
  return s;
}

std::vector<Vec3> vessel_centreline(const SampleVolume& vessel, int n) {
  const auto& g = vessel.labels.geometry;
  const Vec3 extent((g.dims[0] - 1) * g.spacing.x(), (g.dims[1] - 1) * g.spacing.y(),
                    (g.dims[2] - 1) * g.spacing.z());
  std::vector<Vec3> points;
  for (int s = 0; s < n; ++s) points.push_back(g.origin + vessel_point(double(s) / (n - 1), extent));
  return points;
}

SphereTruth sphere_truth(const SampleVolume& sphere) {
  const auto& g = sphere.labels.geometry;
  const Vec3 middle(0.5 * (g.dims[0] - 1), 0.5 * (g.dims[1] - 1), 0.5 * (g.dims[2] - 1));
  return {g.index_to_world(middle + Vec3(0.3, -0.2, 0.1)), 20.0};
}

}  // namespace serpentine
