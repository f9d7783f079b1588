// SPDX-License-Identifier: GPL-3.0-or-later
#include <fmt/format.h>

#include <set>

#include "serpentine/exporters/obj.h"

namespace serpentine {
namespace {
/// OBJ and MTL names are single tokens on one line: blanks and control characters become '_'.
std::string token(std::string s) {
  for (char& c : s)
    if (static_cast<unsigned char>(c) <= ' ' || c == 127) c = '_';
  return s.empty() ? "unnamed" : s;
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
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
      const Vec3& v = m.positions[i];
      f.obj += fmt::format("v {:.9g} {:.9g} {:.9g}", v.x() * s, v.y() * s, v.z() * s);
      if (!m.colors.empty())  // the common extension (Blender, MeshLab): linear colour after the position
        f.obj += fmt::format(" {:.6f} {:.6f} {:.6f}", m.colors[i].r, m.colors[i].g, m.colors[i].b);
      f.obj += "\n";
    }
    // Our v (glTF's) runs down from the image's top, OBJ's up from its bottom.
    for (const Vec2& t : m.uvs) f.obj += fmt::format("vt {:.7g} {:.7g}\n", t.x(), 1 - t.y());
    for (const Vec3& n : m.normals) f.obj += fmt::format("vn {:.6f} {:.6f} {:.6f}\n", n.x(), n.y(), n.z());
    const bool uv = !m.uvs.empty(), nrm = !m.normals.empty();
    for (const auto& t : m.triangles) {
      f.obj += "f";
      for (int i : t) {
        const std::size_t k = v_base + std::size_t(i);
        f.obj += uv && nrm ? fmt::format(" {0}/{0}/{0}", k)
                 : nrm     ? fmt::format(" {0}//{0}", k)
                 : uv      ? fmt::format(" {0}/{0}", k)
                           : fmt::format(" {}", k);
      }
      f.obj += "\n";
    }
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
