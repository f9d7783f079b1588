// SPDX-License-Identifier: GPL-3.0-or-later
#include <fmt/compile.h>
#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <iterator>
#include <set>
#include <vector>

#include "serpentine/exporters/obj.h"

namespace serpentine {
namespace {
/// OBJ and MTL names are single tokens on one line: blanks and control characters become '_'.
std::string token(std::string s) {
  for (char& c : s)
    if (static_cast<unsigned char>(c) <= ' ' || c == 127) c = '_';
  return s.empty() ? "unnamed" : s;
}

// Appends lines 0..n-1, each made by line(buffer, i), formatted in parallel blocks and joined in
// order: the bytes do not depend on the thread count. (One fmt::format and one string per line
// took a sixth of meshing a CT's label to OBJ; docs/volumes.md, "Measured".)
template <class F>
void append_lines(std::string& out, std::size_t n, const F& line) {
  constexpr std::size_t kBlock = 16384;
  std::vector<fmt::memory_buffer> blocks((n + kBlock - 1) / kBlock);
  tbb::parallel_for(std::size_t(0), blocks.size(), [&](std::size_t b) {
    for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) line(blocks[b], i);
  });
  std::size_t size = out.size();
  for (const auto& b : blocks) size += b.size();
  out.reserve(size);
  for (const auto& b : blocks) out.append(b.data(), b.size());
}

void append_int(fmt::memory_buffer& out, std::size_t k) {
  const fmt::format_int text(k);
  out.append(text.data(), text.data() + text.size());
}
}  // namespace

ObjFiles write_obj(const Assembly& a, const std::string& mtl_name,
                   const std::vector<std::string>& texture_files) {
  ObjFiles f;
  const double s = a.metres_per_unit;
  f.obj = fmt::format("# Serpentine {}: {} parts, units: metres\nmtllib {}\n", SERPENTINE_VERSION_STRING,
                      a.parts.size(), mtl_name);
  f.mtl = "# Serpentine materials (linear base colour, PBR roughness/metallic)\n";
  std::set<std::string> written;
  auto material = [&](const Material& m) {
    if (!written.insert(token(m.name)).second) return;
    f.mtl += fmt::format(
        "newmtl {}\nKd {:.6f} {:.6f} {:.6f}\nKs 0.04 0.04 0.04\nd {:.6f}\nPr {:.4f}\nPm {:.4f}\n\n",
        token(m.name), m.base_color.r, m.base_color.g, m.base_color.b, m.base_color.a, m.roughness,
        m.metallic);
    f.mtl.pop_back();  // the blank line goes after the maps
    if (m.emissive != Vec3::Zero())
      f.mtl += fmt::format("Ke {:.6f} {:.6f} {:.6f}\n", m.emissive.x(), m.emissive.y(), m.emissive.z());
    auto map = [&](const char* key, const TextureRef& t) {
      if (t && std::size_t(t.texture) < texture_files.size())
        f.mtl += fmt::format("{} {}\n", key, texture_files[std::size_t(t.texture)]);
    };
    map("map_Kd", m.base_color_texture);
    map("map_Ke", m.emissive_texture);
    map("norm", m.normal_texture);
    map("map_Bump", m.normal_texture);  // what Blender's importer reads as the normal map
    f.mtl += "\n";
  };
  std::size_t v_base = 1;
  for (const Part& p : a.parts) {
    const TriangleMesh& m = p.mesh;
    material(p.material);
    f.obj += fmt::format("o {}\nusemtl {}\n", token(p.name), token(p.material.name));
    append_lines(f.obj, m.positions.size(), [&](fmt::memory_buffer& out, std::size_t i) {
      const Vec3& v = m.positions[i];
      fmt::format_to(std::back_inserter(out), FMT_COMPILE("v {:.9g} {:.9g} {:.9g}"), v.x() * s, v.y() * s,
                     v.z() * s);
      if (!m.colors.empty())  // the common extension (Blender, MeshLab): linear colour after the position
        fmt::format_to(std::back_inserter(out), FMT_COMPILE(" {:.6f} {:.6f} {:.6f}"), m.colors[i].r,
                       m.colors[i].g, m.colors[i].b);
      out.push_back('\n');
    });
    // Our v (glTF's) runs down from the image's top, OBJ's up from its bottom.
    append_lines(f.obj, m.uvs.size(), [&](fmt::memory_buffer& out, std::size_t i) {
      fmt::format_to(std::back_inserter(out), FMT_COMPILE("vt {:.7g} {:.7g}\n"), m.uvs[i].x(),
                     1 - m.uvs[i].y());
    });
    append_lines(f.obj, m.normals.size(), [&](fmt::memory_buffer& out, std::size_t i) {
      const Vec3& n = m.normals[i];
      fmt::format_to(std::back_inserter(out), FMT_COMPILE("vn {:.6f} {:.6f} {:.6f}\n"), n.x(), n.y(), n.z());
    });
    // Each corner as k/k/k, k//k, k/k or k: the same index into v, vt and vn.
    const std::string_view slash = !m.uvs.empty() ? "/" : "//";
    const int copies = int(!m.uvs.empty()) + int(!m.normals.empty());
    append_lines(f.obj, m.triangles.size(), [&](fmt::memory_buffer& out, std::size_t t) {
      out.push_back('f');
      for (int i : m.triangles[t]) {
        const std::size_t k = v_base + std::size_t(i);
        out.push_back(' ');
        append_int(out, k);
        for (int c = 0; c < copies; ++c) {
          const std::string_view sep = c == 0 ? slash : std::string_view("/");
          out.append(sep.data(), sep.data() + sep.size());
          append_int(out, k);
        }
      }
      out.push_back('\n');
    });
    v_base += m.positions.size();
  }
  for (const Line& l : a.lines) {
    material(l.material);
    f.obj += fmt::format("o {}\nusemtl {}\n", token(l.name), token(l.material.name));
    for (const Vec3& v : l.points)
      f.obj += fmt::format("v {:.9g} {:.9g} {:.9g}\n", v.x() * s, v.y() * s, v.z() * s);
    f.obj += "l";
    for (std::size_t i = 0; i < l.points.size(); ++i) f.obj += fmt::format(" {}", v_base + i);
    f.obj += "\n";
    v_base += l.points.size();
  }
  return f;
}

}  // namespace serpentine
