// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/model/tube.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "serpentine/core/error.h"
#include "serpentine/curve/arc_length.h"
#include "serpentine/curve/clearance.h"
#include "serpentine/curve/frames.h"

namespace serpentine {
namespace {

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// A tilted ring's far side moves back along the curve by radius·sin(tilt). Over a transition of
// length F the smoothstep's steepest slope is 1.5/F, so the far side recedes at up to
// 1.5·radius·tilt/F per unit of arc length; kept below kMaxRecede, successive rings never cross.
constexpr double kMaxRecede = 0.6;

/// Length over which a section's end flares and tilts (and the next section's start un-tilts).
double flare_length(const TubeSection& t) {
  const double rho = t.radii[0] * t.cap_scale, tilt = deg_to_rad(t.cap_tilt_deg);
  return std::min(std::max(2.0 * t.radii[0], 1.5 * rho * tilt / kMaxRecede), 0.45 * (t.s1 - t.s0));
}
/// The cap tilt the section can carry without folding: the requested one, or less on short sections.
double effective_tilt_deg(const TubeSection& t) {
  const double rho = t.radii[0] * t.cap_scale;
  return std::min(t.cap_tilt_deg, rad_to_deg(kMaxRecede * flare_length(t) / (1.5 * rho)));
}
double flare_weight(const TubeSection& t, double s) {
  const double f = flare_length(t);
  return smoothstep((s - (t.s1 - f)) / f);
}
double radius_multiplier(const TubeSection& t, double s) {
  return 1 + (t.cap_scale - 1) * flare_weight(t, s);
}

/// Unit vector a fraction `w` of the way from unit `a` to unit `b` along the great circle.
Vec3 slerp(const Vec3& a, const Vec3& b, double w) {
  const double omega = std::acos(std::clamp(a.dot(b), -1.0, 1.0));
  if (omega < 1e-9) return a;
  return ((std::sin((1 - w) * omega) * a + std::sin(w * omega) * b) / std::sin(omega)).normalized();
}

/// The cap plane's normal: the tangent turned toward the eye by the tilt (never past the eye).
Vec3 cap_normal(const Vec3& tangent, const Vec3& centre, const Vec3& eye, double tilt_deg) {
  const Vec3 d = (eye - centre).normalized();
  const double alpha = std::acos(std::clamp(tangent.dot(d), -1.0, 1.0));
  if (alpha < 1e-9) return tangent;
  return slerp(tangent, d, std::min(1.0, deg_to_rad(tilt_deg) / alpha));
}

/// The curve's frames (the curve stage's one table), looked up at the curve's own points.
struct CurveFrames {
  const NurbsCurve& curve;
  const ArcLength& arc;
  FrameTable table;
  Frame at(double s) const { return table.on_curve(curve, arc, s); }
};

/// One ring station: its centre, the in-plane axes (u, v) of its tilted plane, the plane normal,
/// the radius multiplier and its arc length.
struct Ring {
  Vec3 centre, u, v, normal;
  Vec3 tangent;  ///< the curve's tangent at the centre (the ring plane may be tilted away from it)
  double mult = 1, s = 0;
};

std::vector<Ring> section_rings(const TubeSection& t, const std::optional<Vec3>& previous_cap,
                                const Vec3& eye, const CurveFrames& frames, const TubeOptions& o) {
  const double r0 = t.radii[0];
  // A later section starts just behind the previous cap, parallel to it.
  const double s_begin = previous_cap ? std::max(0.0, t.s0 - 0.05 * r0) : t.s0;
  const Frame end_frame = frames.at(t.s1);
  const Vec3 n_end = cap_normal(end_frame.tangent, end_frame.origin, eye, effective_tilt_deg(t));
  // The start un-tilts from the previous cap's plane over a length chosen the same way as the flare.
  double f_start = 1;
  if (previous_cap) {
    const double angle = std::acos(std::clamp(frames.at(s_begin).tangent.dot(*previous_cap), -1.0, 1.0));
    f_start = std::min(std::max(2.0 * r0, 1.5 * r0 * angle / kMaxRecede), 0.45 * (t.s1 - t.s0));
  }
  auto make = [&](double s) {
    const Frame fr = frames.at(s);
    Vec3 n = fr.tangent;
    if (previous_cap) n = slerp(n, *previous_cap, 1 - smoothstep((s - s_begin) / f_start));
    n = slerp(n, n_end, flare_weight(t, s));
    Ring r;
    r.centre = fr.origin;
    r.u = (Eigen::Quaterniond::FromTwoVectors(fr.tangent, n) * fr.normal).normalized();
    r.u = (r.u - r.u.dot(n) * n).normalized();
    r.v = n.cross(r.u);
    r.normal = n;
    r.tangent = fr.tangent;
    r.mult = radius_multiplier(t, s);
    r.s = s;
    return r;
  };
  // Walk in fine steps; keep a ring wherever spacing, turning, tilt or flare has moved on enough.
  // A section far longer than it is thick (a curve 10^8 units long around a radius of 6) would walk
  // without end and need more rings than memory holds: refused, at a million fine steps.
  const double h = std::min(r0 / 8, (t.s1 - s_begin) / 64);
  if (!((t.s1 - s_begin) / h <= 1e6))
    throw InputError(
        "", "sections",
        fmt::format("a section {:.4g} units long and {:.4g} in radius needs more than a million steps; "
                    "a section at most 125000 radii long expected (a smaller curve.box or depth, or a "
                    "wider section)",
                    t.s1 - s_begin, r0));
  const double max_turn = deg_to_rad(o.max_turn_deg);
  std::vector<Ring> rings{make(s_begin)};
  for (double s = s_begin + h; s < t.s1 - 0.5 * h; s += h) {
    const Ring r = make(s);
    const Ring& last = rings.back();
    if (s - last.s >= o.max_step_radii * r0 ||
        std::acos(std::clamp(r.tangent.dot(last.tangent), -1.0, 1.0)) >= max_turn ||
        std::acos(std::clamp(r.normal.dot(last.normal), -1.0, 1.0)) >= max_turn ||
        std::abs(r.mult - last.mult) >= 0.04)
      rings.push_back(r);
  }
  rings.push_back(make(t.s1));
  return rings;
}

/// Adds a (rings × segments) surface of radius radius·mult; outward normals, or inward when `inner`.
void add_wall(TriangleMesh& m, const std::vector<Ring>& rings, double radius, int segs, bool inner) {
  const int base = int(m.positions.size()), cols = segs + 1;
  const double circumference = 2 * kPi * radius;
  for (const Ring& r : rings)
    for (int a = 0; a <= segs; ++a) {
      const double th = 2 * kPi * (a % segs) / segs;
      m.positions.push_back(r.centre + radius * r.mult * (std::cos(th) * r.u + std::sin(th) * r.v));
      m.uvs.emplace_back(double(a) / segs, r.s / circumference);
      m.normals.push_back(Vec3::Zero());
    }
  auto id = [&](int j, int a) { return base + j * cols + a; };
  for (int j = 0; j + 1 < int(rings.size()); ++j)
    for (int a = 0; a < segs; ++a) {
      std::array<int, 3> t1{id(j, a), id(j, a + 1), id(j + 1, a)},
          t2{id(j, a + 1), id(j + 1, a + 1), id(j + 1, a)};
      if (inner) std::swap(t1[1], t1[2]), std::swap(t2[1], t2[2]);
      m.triangles.push_back(t1);
      m.triangles.push_back(t2);
    }
  // Smooth normals: area-weighted face normals summed around each vertex, the seam welded.
  for (int j = 0; j + 1 < int(rings.size()); ++j)
    for (int a = 0; a < segs; ++a) {
      const int q[4] = {id(j, a), id(j, a + 1), id(j + 1, a + 1), id(j + 1, a)};
      const Vec3 n = (m.positions[std::size_t(q[2])] - m.positions[std::size_t(q[0])])
                         .cross(m.positions[std::size_t(q[3])] - m.positions[std::size_t(q[1])]);
      for (int k : q) {
        const int jj = (k - base) / cols, aa = ((k - base) % cols) % segs;
        m.normals[std::size_t(id(jj, aa))] += n;
      }
    }
  for (int j = 0; j < int(rings.size()); ++j) {
    m.normals[std::size_t(id(j, segs))] = m.normals[std::size_t(id(j, 0))];
    for (int a = 0; a <= segs; ++a) {
      Vec3& n = m.normals[std::size_t(id(j, a))];
      n = (inner ? -1.0 : 1.0) * n.normalized();
    }
  }
}

/// A flat end face on `ring`: an annulus from r_in to r_out (a disc when r_in is 0), facing
/// along the ring normal when `forward`, against it otherwise.
void add_end_face(TriangleMesh& m, const Ring& ring, double r_out, double r_in, int segs, bool forward) {
  const Vec3 n = forward ? ring.normal : Vec3(-ring.normal);
  auto point = [&](double r, int a) {
    const double th = 2 * kPi * (a % segs) / segs;
    return Vec3(ring.centre + r * ring.mult * (std::cos(th) * ring.u + std::sin(th) * ring.v));
  };
  auto add = [&](const Vec3& p, double r, int a) {
    m.positions.push_back(p);
    m.normals.push_back(n);
    const double th = 2 * kPi * a / segs;
    m.uvs.emplace_back(0.5 + 0.5 * r / r_out * std::cos(th), 0.5 + 0.5 * r / r_out * std::sin(th));
    return int(m.positions.size()) - 1;
  };
  auto tri = [&](int a, int b, int c) {
    m.triangles.push_back(forward ? std::array<int, 3>{a, b, c} : std::array<int, 3>{a, c, b});
  };
  if (r_in <= 0) {
    const int centre = add(ring.centre, 0, 0);
    std::vector<int> rim;
    for (int a = 0; a < segs; ++a) rim.push_back(add(point(r_out, a), r_out, a));
    for (int a = 0; a < segs; ++a) tri(centre, rim[std::size_t(a)], rim[std::size_t((a + 1) % segs)]);
    return;
  }
  std::vector<int> in, out;
  for (int a = 0; a < segs; ++a) {
    in.push_back(add(point(r_in, a), r_in, a));
    out.push_back(add(point(r_out, a), r_out, a));
  }
  for (int a = 0; a < segs; ++a) {
    const std::size_t b = std::size_t((a + 1) % segs);
    tri(in[std::size_t(a)], out[std::size_t(a)], out[b]);
    tri(in[std::size_t(a)], out[b], in[b]);
  }
}

void check_sections(const std::vector<TubeSection>& sections) {
  for (std::size_t k = 0; k < sections.size(); ++k) {
    const TubeSection& t = sections[k];
    const std::string field = "sections[" + std::to_string(k) + "]";
    if (!(t.s1 > t.s0))
      throw std::invalid_argument("build_tube: " + field + ": a section of positive length expected");
    if (t.radii.empty() || t.names.size() != t.radii.size() || t.materials.size() != t.radii.size())
      throw std::invalid_argument("build_tube: " + field +
                                  ": one name, radius and material per layer expected");
    for (std::size_t i = 0; i < t.radii.size(); ++i)
      if (!(t.radii[i] > 0) || (i > 0 && !(t.radii[i] < t.radii[i - 1])))
        throw std::invalid_argument(
            "build_tube: " + field +
            ".layers: radii > 0 and strictly decreasing from the outermost layer expected");
  }
}

/// The outer radius (with flare) of whichever section covers arc length s (the larger where two meet).
double outer_radius(const std::vector<TubeSection>& sections, double s) {
  double r = 0;
  for (const TubeSection& t : sections)
    if (s >= t.s0 - 0.05 * t.radii[0] && s <= t.s1) r = std::max(r, t.radii[0] * radius_multiplier(t, s));
  return r;
}

}  // namespace

std::vector<Part> build_tube(const NurbsCurve& curve, const Vec3& eye,
                             const std::vector<TubeSection>& sections, const TubeOptions& o) {
  check_sections(sections);
  const ArcLength arc(curve);
  // One twist along the whole curve: every section's rings start from the same table.
  const Vec3 t0 = curve.derivatives(curve.u_min(), 1)[1].normalized();
  const CurveFrames frames{curve, arc, FrameTable(curve, arc, 4096, orthogonal_to(t0, Vec3::UnitY()))};
  std::vector<Part> parts;
  std::optional<Vec3> previous_cap;
  for (std::size_t k = 0; k < sections.size(); ++k) {
    const TubeSection& t = sections[k];
    const std::vector<Ring> rings = section_rings(t, previous_cap, eye, frames, o);
    for (std::size_t i = 0; i < t.radii.size(); ++i) {
      Part p;
      p.name = "section_" + std::to_string((t.index >= 0 ? std::size_t(t.index) : k) + 1) + "/" + t.names[i];
      p.material = t.materials[i];
      const double r_in = i + 1 < t.radii.size() ? t.radii[i + 1] : 0.0;
      add_wall(p.mesh, rings, t.radii[i], o.segments, false);
      if (r_in > 0) add_wall(p.mesh, rings, r_in, o.segments, true);
      add_end_face(p.mesh, rings.front(), t.radii[i], r_in, o.segments, false);
      add_end_face(p.mesh, rings.back(), t.radii[i], r_in, o.segments, true);
      parts.push_back(std::move(p));
    }
    previous_cap = rings.back().normal;
  }
  return parts;
}

ClearanceReport check_clearance(const NurbsCurve& curve, const std::vector<TubeSection>& sections,
                                int samples) {
  check_sections(sections);
  const ArcLength arc(curve);
  std::vector<ClearanceSample> x;
  for (int i = 0; i < samples; ++i) {
    const double si = arc.total() * i / (samples - 1);
    const auto d = curve.derivatives(arc.param_at(si), 2);
    const double speed = d[1].norm(), kappa = d[1].cross(d[2]).norm() / (speed * speed * speed);
    x.push_back({si, d[0], outer_radius(sections, si),
                 kappa > 0 ? 1 / kappa : std::numeric_limits<double>::infinity()});
  }
  ClearanceReport rep;
  static_cast<Clearance&>(rep) = measure_clearance(x);
  rep.shrink_factor = std::min({1.0, rep.min_curvature_ratio / 1.05, rep.min_gap_ratio / 1.05});
  return rep;
}

std::string ClearanceReport::describe() const {
  std::string out;
  if (min_curvature_ratio < 1)
    out += fmt::format(
        "the tube is {:.2f}x wider than the curve's radius of curvature at arc length {:.1f} (it would fold "
        "over)",
        1 / min_curvature_ratio, curvature_worst_s);
  if (min_gap_ratio < 1)
    out += fmt::format(
        "{}the tube at arc length {:.1f} comes within {:.0f}% of its width of the tube at {:.1f} (they would "
        "touch)",
        out.empty() ? "" : "; ", gap_worst_s0, 100 * min_gap_ratio, gap_worst_s1);
  if (out.empty())
    out = fmt::format("clear (curvature ratio {:.2f}, gap ratio {:.2f})", min_curvature_ratio, min_gap_ratio);
  return out;
}

std::vector<TubeSection> scaled(std::vector<TubeSection> sections, double factor) {
  for (TubeSection& t : sections)
    for (double& r : t.radii) r *= factor;
  return sections;
}

}  // namespace serpentine
