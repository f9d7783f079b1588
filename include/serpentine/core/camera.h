// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The pinhole camera of a scene: rays through image pixels and projection back to pixels.

#include <vector>

#include "serpentine/core/geometry.h"

namespace serpentine {

/// Image size in pixels.
struct ImageSize {
  int width = 1280;
  int height = 960;
};

/// A perspective camera. The image plane spans `fov_deg` vertically; pixels are continuous
/// coordinates with (0,0) the top-left corner of the image and (width,height) the bottom-right.
struct Camera {
  Vec3 position{0, 0, 800};  ///< eye position, world units
  Vec3 look_at{0, 0, 0};     ///< a point the camera looks at, world units
  Vec3 up{0, 1, 0};          ///< approximate up vector (need not be orthogonal to the view)
  double fov_deg = 40;       ///< vertical field of view, degrees, in (0, 180)

  /// Unit view direction (towards look_at).
  Vec3 forward() const;
  /// Unit right vector (forward × up, normalized).
  Vec3 right() const;
  /// Unit true-up vector (right × forward).
  Vec3 true_up() const;

  /// Direction of the ray through pixel `px`, scaled so that its component along forward() is 1:
  /// the point at view depth `z` (distance along forward()) is `position + z * ray_direction(px)`.
  Vec3 ray_direction(const Vec2& px, const ImageSize& image) const;

  /// Pixel position of world point `p` (which must lie in front of the camera).
  Vec2 project(const Vec3& p, const ImageSize& image) const;

  /// Distance of `p` in front of the camera along forward(), world units.
  double view_depth(const Vec3& p) const { return (p - position).dot(forward()); }
};

/// A camera's rays for one image size: its basis and field of view computed once, since a still
/// casts millions of rays (recomputing them for every sample was a third of a still's time).
class CameraRays {
 public:
  CameraRays(const Camera& camera, const ImageSize& image);
  /// Camera::ray_direction(px, image), to the last bit.
  Vec3 direction(const Vec2& px) const;
  const Vec3& true_up() const { return up_; }

 private:
  Vec3 forward_, right_, up_;
  double half_h_, aspect_, width_, height_;
};

/// A directional light of the rig that travels with the camera (docs/architecture.md, "Lights").
struct CameraLight {
  const char* name;
  Vec3 direction;    ///< towards the light, unit, world
  double intensity;  ///< relative to the key light's 0.85
  bool shadows;
};

/// Key, fill and rim lights fixed to the camera, so a still reads the same from any viewpoint: the
/// still's lights, and the lights written into the glTF.
std::vector<CameraLight> camera_lights(const Camera& camera);

/// A camera looking at the centre of the box {lo, hi} from direction `from`, far enough back that
/// the box's bounding sphere fits the vertical field of view.
Camera frame_bounds(const Vec3& lo, const Vec3& hi, const Vec3& from, const Vec3& up, double fov_deg = 40);

}  // namespace serpentine
