// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/core/camera.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace serpentine {

Vec3 Camera::forward() const { return (look_at - position).normalized(); }
Vec3 Camera::right() const { return forward().cross(up).normalized(); }
Vec3 Camera::true_up() const { return right().cross(forward()); }

Vec3 Camera::ray_direction(const Vec2& px, const ImageSize& image) const {
  return CameraRays(*this, image).direction(px);
}

CameraRays::CameraRays(const Camera& camera, const ImageSize& image)
    : forward_(camera.forward()),
      right_(forward_.cross(camera.up).normalized()),
      up_(right_.cross(forward_)),
      half_h_(std::tan(deg_to_rad(camera.fov_deg) / 2)),
      aspect_(double(image.width) / double(image.height)),
      width_(image.width),
      height_(image.height) {}

Vec3 CameraRays::direction(const Vec2& px) const {
  const double sx = (2.0 * px.x() / width_ - 1.0) * half_h_ * aspect_;
  const double sy = (1.0 - 2.0 * px.y() / height_) * half_h_;
  return forward_ + sx * right_ + sy * up_;
}

Vec2 Camera::project(const Vec3& p, const ImageSize& image) const {
  const Vec3 d = p - position;
  const double z = d.dot(forward());
  const double half_h = std::tan(deg_to_rad(fov_deg) / 2);
  const double aspect = double(image.width) / double(image.height);
  const double sx = d.dot(right()) / z / (half_h * aspect);
  const double sy = d.dot(true_up()) / z / half_h;
  return {(sx + 1.0) * image.width / 2.0, (1.0 - sy) * image.height / 2.0};
}

std::vector<CameraLight> camera_lights(const Camera& cam) {
  const Vec3 r = cam.right(), u = cam.true_up(), b = -cam.forward();
  return {{"key", (-0.45 * r + 0.75 * u + 0.5 * b).normalized(), 0.85, true},
          {"fill", (0.7 * r + 0.15 * u + 0.7 * b).normalized(), 0.30, true},
          {"rim", (0.1 * r + 0.6 * u - 0.8 * b).normalized(), 0.30, false}};
}

Camera frame_bounds(const Vec3& lo, const Vec3& hi, const Vec3& from, const Vec3& up, double fov_deg) {
  Camera c;
  c.look_at = (lo + hi) / 2;
  const double radius = std::max(0.5 * (hi - lo).norm(), 1e-9);
  c.position = c.look_at + from.normalized() * (1.1 * radius / std::sin(deg_to_rad(fov_deg) / 2));
  c.up = up;
  c.fov_deg = fov_deg;
  return c;
}

}  // namespace serpentine
