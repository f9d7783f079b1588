// SPDX-License-Identifier: GPL-3.0-or-later
// Export round trips: glTF/GLB written, read back by tinygltf: same parts, counts, bounds, camera.
#include <CGAL/IO/OFF.h>
#include <CGAL/Simple_cartesian.h>
#include <gtest/gtest.h>
#include <tbb/task_arena.h>
#include <zlib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "serpentine/core/error.h"
#include "serpentine/exporters/gltf.h"
#include "serpentine/exporters/mesh_read.h"
#include "serpentine/exporters/obj.h"
#include "serpentine/exporters/png.h"
#include "serpentine/model/assembly.h"

namespace serpentine {
namespace {

namespace fs = std::filesystem;

Assembly demo_like() {
  const Scene s = parse_scene(
      R"({"curve": {"box": [260, 160, 1020, 800], "grid": [3, 4], "start": [260, 160], "end": [1020, 800],
      "depth": {"spacing": "uniform", "change": 700, "offset": 130}},
    "camera": {"position": [30, -20, 800], "look_at": [0, 10, 0], "up": [0.1, 1, 0], "fov_deg": 35},
    "layers": [{"name": "jacket", "radius": 7.5, "color": "#2f3440"}, {"name": "core", "radius": 3, "metallic": 1}],
    "sections": [{"length": 1}, {"length": 1}], "tube": {"segments": 16}})",
      "scene.json");
  return make_tube_assembly(s, make_scene_curve(s)).assembly;
}

void expect_same(const Assembly& a, const Assembly& back) {
  const Eigen::Quaterniond turn = up_rotation(a.camera);
  EXPECT_GT(turn.vec().norm(), 0.01);  // the scene's up, (0.1, 1, 0), is not +Y
  ASSERT_EQ(back.parts.size(), a.parts.size());
  for (std::size_t i = 0; i < a.parts.size(); ++i) {
    const TriangleMesh &m = a.parts[i].mesh, &r = back.parts[i].mesh;
    EXPECT_EQ(back.parts[i].name, a.parts[i].name);
    EXPECT_EQ(r.positions.size(), m.positions.size());
    EXPECT_EQ(r.triangles.size(), m.triangles.size());
    EXPECT_EQ(r.normals.size(), m.normals.size());
    EXPECT_EQ(r.uvs.size(), m.uvs.size());
    // Millimetres to metres, turned so that the scene's up is glTF's +Y, to float precision.
    for (std::size_t j : {std::size_t(0), m.positions.size() / 2, m.positions.size() - 1}) {
      EXPECT_LT((r.positions[j] - turn * m.positions[j] * 0.001).norm(), 1e-6);
    }
    EXPECT_EQ(r.triangles, m.triangles);
    EXPECT_NEAR(back.parts[i].material.base_color.r, a.parts[i].material.base_color.r, 1e-6);
    EXPECT_EQ(back.parts[i].material.metallic, a.parts[i].material.metallic);
  }
  ASSERT_EQ(back.lines.size(), a.lines.size());
  EXPECT_EQ(back.lines[0].points.size(), a.lines[0].points.size());
  // The camera comes back in metres, looking the same way, turned with the rest; its up is +Y.
  EXPECT_LT((back.camera.position - turn * a.camera.position * 0.001).norm(), 1e-9);
  EXPECT_NEAR(back.camera.forward().dot(turn * a.camera.forward()), 1, 1e-9);
  EXPECT_NEAR(back.camera.true_up().dot(turn * a.camera.true_up()), 1, 1e-9);
  EXPECT_NEAR((turn * a.camera.up.normalized()).dot(Vec3::UnitY()), 1, 1e-12);
  EXPECT_NEAR(back.camera.fov_deg, a.camera.fov_deg, 1e-9);
  EXPECT_EQ(back.image.width, 1280);
}

TEST(Gltf, GlbRoundTrip) {
  const Assembly a = demo_like();
  const std::string glb = write_glb(a);
  EXPECT_EQ(glb.compare(0, 4, "glTF"), 0);
  expect_same(a, read_gltf_bytes(glb, "x.glb"));
  EXPECT_EQ(write_glb(a), glb) << "export must be deterministic";
}

TEST(Gltf, GltfWithExternalBinRoundTrip) {
  const Assembly a = demo_like();
  const GltfFiles g = write_gltf(a, "model.bin", {});
  const auto doc = nlohmann::json::parse(g.json);
  EXPECT_EQ(doc["buffers"][0]["uri"], "model.bin");
  EXPECT_EQ(doc["buffers"][0]["byteLength"], g.bin.size());
  EXPECT_EQ(doc["asset"]["version"], "2.0");
  EXPECT_EQ(doc["cameras"][0]["type"], "perspective");
  const auto dir = std::filesystem::temp_directory_path() / ("serpentine_gltf_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "model.gltf") << g.json;
  std::ofstream(dir / "model.bin", std::ios::binary) << g.bin;
  expect_same(a, read_gltf(dir / "model.gltf"));
  std::filesystem::remove_all(dir);
}

// The still's lights travel in the file (KHR_lights_punctual): three directional lights, children of
// the camera node, each shining (down its node's -Z) opposite to camera_lights()'s direction toward
// it; a plain import renders lit as the still is.
TEST(Gltf, TheStillsLightsAreWrittenWithTheCamera) {
  const Assembly a = demo_like();
  const auto doc = nlohmann::json::parse(write_gltf(a, "x.bin", {}).json);
  const auto& used = doc.at("extensionsUsed");
  EXPECT_NE(std::find(used.begin(), used.end(), "KHR_lights_punctual"), used.end());
  const auto& lights = doc.at("extensions").at("KHR_lights_punctual").at("lights");
  ASSERT_EQ(lights.size(), 3u);
  const auto& nodes = doc.at("nodes");
  std::size_t camera = nodes.size();
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].contains("camera")) camera = i;
  ASSERT_LT(camera, nodes.size());
  auto quaternion = [](const nlohmann::json& n) {
    const auto r = n.at("rotation");
    return Eigen::Quaterniond(r[3].get<double>(), r[0].get<double>(), r[1].get<double>(), r[2].get<double>());
  };
  const Eigen::Quaterniond cam = quaternion(nodes[camera]);
  const auto rig = camera_lights(a.camera);
  const auto& children = nodes[camera].at("children");
  ASSERT_EQ(children.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& light = nodes[children[k].get<std::size_t>()];
    const int index = light.at("extensions").at("KHR_lights_punctual").at("light");
    EXPECT_EQ(lights[std::size_t(index)].at("type"), "directional");
    EXPECT_GT(lights[std::size_t(index)].at("intensity").get<double>(), 0);
    const Vec3 shines = cam * quaternion(light) * Vec3(0, 0, -1);  // in the root's frame: the scene's
    EXPECT_NEAR(shines.dot(-rig[k].direction), 1, 1e-6) << rig[k].name;
  }
}

TEST(Gltf, ReadingBadFilesNamesTheFile) {
  try {
    read_gltf_bytes("{\"asset\": {\"version\": \"2.0\"}, \"scenes\": [{\"nodes\": []}]}", "empty.gltf");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "empty.gltf");
    EXPECT_EQ(e.field(), "glTF");
  }
  EXPECT_THROW(read_gltf_bytes("glTF\x02\0\0\0garbage", "broken.glb"), InputError);
  EXPECT_THROW(read_gltf_bytes("not json at all", "text.gltf"), InputError);
}

TEST(Obj, PartsBecomeObjectsWithTheirCounts) {
  const Assembly a = demo_like();
  const ObjFiles f = write_obj(a, "m.mtl", {});
  std::istringstream in(f.obj);
  std::string line;
  std::size_t v = 0, vt = 0, vn = 0, faces = 0, objects = 0, lines = 0;
  while (std::getline(in, line)) {
    const std::string tag = line.substr(0, line.find(' '));
    v += tag == "v", vt += tag == "vt", vn += tag == "vn", faces += tag == "f", objects += tag == "o",
        lines += tag == "l";
  }
  std::size_t line_points = 0;
  for (const Line& l : a.lines) line_points += l.points.size();
  EXPECT_EQ(v, a.vertex_count() + line_points);
  EXPECT_EQ(faces, a.triangle_count());
  EXPECT_EQ(vt, a.vertex_count());
  EXPECT_EQ(vn, a.vertex_count());
  EXPECT_EQ(objects, a.parts.size() + a.lines.size());
  EXPECT_EQ(lines, a.lines.size());
  EXPECT_NE(f.obj.find("mtllib m.mtl"), std::string::npos);
  EXPECT_NE(f.mtl.find("newmtl jacket"), std::string::npos);
  EXPECT_NE(f.mtl.find("Pm 1.0000"), std::string::npos);
}

// tinyobjloader reads "nan", "inf" and 1e400 as 0 without a word: the OBJ reader refuses them
// first, naming the line (issue: never a silent wrong answer).
TEST(Obj, NumbersThatAreNotFiniteAreRefusedWithTheirLine) {
  const fs::path dir = fs::temp_directory_path() / "serpentine_obj_numbers";
  fs::create_directories(dir);
  for (const std::string bad : {"nan", "inf", "1e400", "1.0.0", "0x"}) {
    const fs::path file = dir / "bad.obj";
    std::ofstream(file) << "# a tetrahedron\nv 0 0 0\nv 1 0 0\nv 0 1 " << bad
                        << "\nv 0 0 1\nf 1 2 3\nf 1 3 4\n";
    try {
      read_mesh_asset(file);
      ADD_FAILURE() << bad << " was read";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("line 4: finite numbers expected, got '" + bad + "'"),
                std::string::npos)
          << e.what();
    }
  }
  std::ofstream(dir / "good.obj") << "v 0 0 0 # a comment\r\nv 1e-400 0 0\nv 0 1 0\t\nvt 0.5 0.5\nf 1 2 3\n";
  EXPECT_EQ(read_mesh_asset(dir / "good.obj").parts.at(0).mesh.triangles.size(), 1u);
  fs::remove_all(dir);
}

// OFF is read line by line (mesh_check.cpp): a face's colour and a '#' comment are not corners.
// OpenMesh, which read OFF before, took a plain OFF's face colour for the next face's corner count:
// a fuzzed face line ending in 4444444444444444446 made it push 4e9 corners.
TEST(Off, FaceColoursCommentsAndPolygonsAreReadLineByLine) {
  const fs::path dir = fs::temp_directory_path() / "serpentine_off";
  fs::create_directories(dir);
  std::ofstream(dir / "c.off") << "COFF # colours\n5 3 0\n"
                                  "0 0 0 255 0 0\n"
                                  "1 0 0 0 255 0 255 # RGBA\n"
                                  "1 1 0 1.0 0.5 0\n"
                                  "# a comment between vertices\n"
                                  "0 1 0 0 0 255\n"
                                  "2 2 0 0 0 255\n"
                                  "4 0 1 2 3 0.7 0 0\n"
                                  "3 1 4 2 4444444444444444446 7\n"
                                  "3 0 0 1\n";
  const Assembly a = read_mesh_asset(dir / "c.off");
  ASSERT_EQ(a.parts.size(), 1u);
  const TriangleMesh& m = a.parts[0].mesh;
  EXPECT_EQ(a.parts[0].name, "c");
  ASSERT_EQ(m.positions.size(), 5u);
  EXPECT_EQ(m.positions[4], Vec3(2, 2, 0));
  const std::vector<std::array<int, 3>> fans{{0, 1, 2}, {0, 2, 3}, {1, 4, 2}};  // the quad as a fan
  EXPECT_EQ(m.triangles, fans);
  ASSERT_EQ(m.colors.size(), 5u);
  EXPECT_DOUBLE_EQ(m.colors[0].r, 1);
  EXPECT_DOUBLE_EQ(m.colors[1].g, 1);
  EXPECT_NEAR(m.colors[2].g, 0.214, 1e-3);  // sRGB 0.5 as linear
  EXPECT_DOUBLE_EQ(m.colors[3].b, 1);
  // The same faces in a plain OFF: its face colours are skipped, not read on.
  std::ofstream(dir / "p.off") << "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 .7 0 0\n3 0 2 3 .7 0 0\n";
  EXPECT_EQ(read_mesh_soup(dir / "p.off").triangles, (std::vector<std::array<int, 3>>{{0, 1, 2}, {0, 2, 3}}));
  // Counts on the keyword's line are counts (Geomview's files and CGAL's reader allow it).
  std::ofstream(dir / "k.off") << "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_EQ(read_mesh(dir / "k.off").triangles.size(), 1u);
  // Bad lines are refused, naming the vertex or face.
  const std::vector<std::pair<std::string, std::string>> bad{
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n",
       "faces: face 0: 3 vertex indices expected, the line has 2"},
      {"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "faces: face 0: 3 vertex indices from 0 to 2 expected"},
      {"OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", "vertices: vertex 1: three finite coordinates expected"},
      {"COFF\n3 1 0\n0 0 0 1 1 1\n1 0 0 300 0 0\n0 1 0 0 0 0\n3 0 1 2\n",
       "vertex 1: a colour of three numbers"},
      {"STOFF\n3 1 0\n0 0 0 0 0\n1 0 0 1\n0 1 0 0 1\n3 0 1 2\n", "vertex 1: texture coordinates s t"},
      {"OFF\n3 4\n0.1 0.2 0.3\n0.2 0.3 0.4\n0.3 0.4 0.5\n3 0 1 2\n",
       "the edge count is '0.1'"},  // assimp's invalid.off
      {"OFF BINARY\n", "an ASCII OFF expected"},
      {"4OFF\n3 1 0\n", "a 3D OFF file expected"}};
  for (const auto& [text, want] : bad) {
    std::ofstream(dir / "bad.off") << text;
    for (int reader = 0; reader < 2; ++reader) try {
        reader == 0 ? void(read_mesh_asset(dir / "bad.off")) : void(read_mesh_soup(dir / "bad.off"));
        ADD_FAILURE() << text << " was read";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("bad.off"), std::string::npos) << e.what();
      }
  }
  fs::remove_all(dir);
}

#ifdef SERPENTINE_CGAL_MESHES
// A second reader: every OFF in CGAL's data (138 files: triangles, quads, polygons, colours,
// comments) gives the positions and fans CGAL's own reader gives, or is refused where CGAL fails too.
TEST(Off, CgalsDataIsReadAsCgalReadsIt) {
  using Point = CGAL::Simple_cartesian<double>::Point_3;
  int files = 0, compared = 0;
  for (const auto& entry : fs::directory_iterator(SERPENTINE_CGAL_MESHES)) {
    if (entry.path().extension() != ".off") continue;
    ++files;
    std::vector<Point> points;
    std::vector<std::vector<std::size_t>> polygons;
    std::ifstream in(entry.path());
    const bool cgal = CGAL::IO::read_OFF(in, points, polygons);
    try {
      const TriangleMesh m = read_mesh_soup(entry.path());
      EXPECT_EQ(read_mesh(entry.path()).triangles, m.triangles) << entry.path();  // the asset reader
      ASSERT_TRUE(cgal) << entry.path() << ": read here, refused by CGAL";
      ASSERT_EQ(m.positions.size(), points.size()) << entry.path();
      for (std::size_t v = 0; v < points.size(); ++v)
        ASSERT_EQ(m.positions[v], Vec3(points[v].x(), points[v].y(), points[v].z()))
            << entry.path() << " " << v;
      std::vector<std::array<int, 3>> fans;
      for (const auto& p : polygons)
        for (std::size_t k = 1; k + 1 < p.size(); ++k) {
          const std::array<int, 3> t{int(p[0]), int(p[k]), int(p[k + 1])};
          if (t[0] != t[1] && t[1] != t[2] && t[2] != t[0]) fans.push_back(t);
        }
      EXPECT_EQ(m.triangles, fans) << entry.path();
      ++compared;
    } catch (const InputError& e) {
      EXPECT_FALSE(cgal && !polygons.empty()) << e.what() << " (CGAL read it)";
    }
  }
  EXPECT_GE(files, 100);
  EXPECT_GE(compared, files - 5);
}
#endif

TEST(Png, RoundTrip) {
  RgbaImage img;
  img.width = 3, img.height = 2;
  for (int i = 0; i < 24; ++i) img.pixels.push_back(std::uint8_t(i * 10));
  const RgbaImage back = decode_png(encode_png(img), "x.png");
  EXPECT_EQ(back.width, 3);
  EXPECT_EQ(back.pixels, img.pixels);
  EXPECT_THROW(decode_png("nope", "x.png"), InputError);
}

// An image of many deflate pieces (1.2 MB of filtered rows: five pieces) with noise, gradients and
// flat runs, so most filters are chosen somewhere: stb decodes the same pixels, zlib's own inflate
// accepts the stream (it checks the Adler-32), every chunk's CRC is right, and the bytes are the
// same on one thread as on all of them.
TEST(Png, PiecesDecodeByTwoReaders) {
  RgbaImage img;
  img.width = 613, img.height = 487;
  std::uint32_t state = 12345;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      state = state * 1664525u + 1013904223u;
      const bool noisy = (x / 64 + y / 64) % 3 == 0;
      img.pixels.push_back(std::uint8_t(noisy ? state >> 24 : x));
      img.pixels.push_back(std::uint8_t(noisy ? state >> 16 : y));
      img.pixels.push_back(std::uint8_t(x < 300 ? 40 : x + y));
      img.pixels.push_back(std::uint8_t(y % 7 == 0 ? 128 : 255));
    }
  const std::string png = encode_png(img);
  std::string one;
  tbb::task_arena(1).execute([&] { one = encode_png(img); });
  EXPECT_EQ(png, one);
  const RgbaImage back = decode_png(png, "x.png");
  ASSERT_EQ(back.width, img.width);
  ASSERT_EQ(back.height, img.height);
  EXPECT_EQ(back.pixels, img.pixels);

  auto be32 = [&](std::size_t at) {
    return std::uint32_t(std::uint8_t(png[at])) << 24 | std::uint32_t(std::uint8_t(png[at + 1])) << 16 |
           std::uint32_t(std::uint8_t(png[at + 2])) << 8 | std::uint32_t(std::uint8_t(png[at + 3]));
  };
  ASSERT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n"));
  std::string idat, types;
  for (std::size_t at = 8; at < png.size();) {
    const std::uint32_t n = be32(at);
    ASSERT_LE(at + 12 + n, png.size());
    const auto* chunk = reinterpret_cast<const Bytef*>(png.data() + at + 4);
    EXPECT_EQ(crc32(0, chunk, uInt(n + 4)), be32(at + 8 + n)) << png.substr(at + 4, 4);
    types += png.substr(at + 4, 4) + " ";
    if (png.substr(at + 4, 4) == "IDAT") idat += png.substr(at + 8, n);
    at += 12 + n;
  }
  EXPECT_EQ(types, "IHDR IDAT IEND ");
  const std::size_t stride = std::size_t(img.width) * 4 + 1;
  std::vector<Bytef> rows(stride * std::size_t(img.height));
  uLongf size = uLongf(rows.size());
  ASSERT_EQ(uncompress(rows.data(), &size, reinterpret_cast<const Bytef*>(idat.data()), uLong(idat.size())),
            Z_OK);
  EXPECT_EQ(size, rows.size());
  std::set<int> filters;
  for (int y = 0; y < img.height; ++y) filters.insert(rows[std::size_t(y) * stride]);
  EXPECT_GE(filters.size(), 4u);  // sub, up, average and Paeth at least
}

// A textured asset nobody here wrote (assimp-testmodels' BoxTextured, a 1 m cube): its node name,
// material, texture bytes and UVs survive reading and writing a .glb and reading it back; the
// .gltf refers to the texture file written beside it.
TEST(Gltf, ATexturedAssetKeepsItsTextureUvsMaterialAndName) {
  const std::filesystem::path box = "/usr/share/assimp/models/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb";
  ASSERT_TRUE(std::filesystem::exists(box)) << "assimp-testmodels is missing: run bash cmake/setup.sh";
  const Assembly in = read_gltf(box);
  ASSERT_EQ(in.parts.size(), 1u);
  ASSERT_EQ(in.textures.size(), 1u);
  EXPECT_EQ(in.textures[0].mime_type, "image/png");
  const Part& part = in.parts[0];
  EXPECT_EQ(part.name, "Mesh");  // its node is unnamed: the mesh's name
  ASSERT_TRUE(part.material.base_color_texture);
  EXPECT_EQ(part.material.name, "Texture");
  ASSERT_EQ(part.mesh.uvs.size(), part.mesh.positions.size());
  const auto [lo, hi] = in.bounds();
  EXPECT_NEAR((hi - lo).x(), 1.0, 1e-6);  // metres
  const Assembly back = read_gltf_bytes(write_glb(in), "back.glb");
  ASSERT_EQ(back.textures.size(), 1u);
  EXPECT_EQ(back.textures[0].bytes, in.textures[0].bytes);
  ASSERT_EQ(back.parts.size(), 1u);
  EXPECT_EQ(back.parts[0].name, part.name);
  // Its node sits under the file's root node as it did, under our own root, named as the part.
  std::vector<std::string> path{"serpentine"};
  path.insert(path.end(), part.path.begin(), part.path.end() - 1);
  path.push_back(part.name);
  EXPECT_EQ(back.parts[0].path, path);
  EXPECT_EQ(back.parts[0].material.name, "Texture");
  EXPECT_TRUE(back.parts[0].material.base_color_texture);
  ASSERT_EQ(back.parts[0].mesh.uvs.size(), part.mesh.uvs.size());
  for (std::size_t i = 0; i < part.mesh.uvs.size(); ++i)
    EXPECT_LT((back.parts[0].mesh.uvs[i] - part.mesh.uvs[i]).norm(), 1e-6);
  const GltfFiles g = write_gltf(in, "box.bin", texture_file_names(in, "box"));
  const auto doc = nlohmann::json::parse(g.json);
  EXPECT_EQ(doc["images"][0]["uri"], texture_file_names(in, "box")[0]);
  EXPECT_EQ(doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"], 0);
  // The OBJ's MTL names the same file.
  const ObjFiles o = write_obj(in, "box.mtl", texture_file_names(in, "box"));
  EXPECT_NE(o.mtl.find("map_Kd " + texture_file_names(in, "box")[0]), std::string::npos);
}

// Khronos' 2CylinderEngine (83 nodes nested up to 6 deep, most unnamed): written and read back,
// every part sits under the same chain of nodes (named by index where the file has no names; its
// own node is named as the part, by its mesh where the node has no name), so
// Blender's outliner shows the engine's hierarchy, not a flat list.
TEST(Gltf, AnAssetsNodeHierarchySurvivesTheRoundTrip) {
  const std::filesystem::path engine =
      "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
  ASSERT_TRUE(std::filesystem::exists(engine)) << "assimp-testmodels is missing: run bash cmake/setup.sh";
  const Assembly in = read_gltf(engine);
  ASSERT_GT(in.parts.size(), 20u);
  std::size_t deepest = 0;
  for (const Part& part : in.parts) deepest = std::max(deepest, part.path.size());
  EXPECT_GE(deepest, 3u);
  Assembly out = in;
  out.up_from_camera = false;  // in place: the asset is glTF, +Y up already
  const Assembly back = read_gltf_bytes(write_glb(out), "back.glb");
  ASSERT_EQ(back.parts.size(), in.parts.size());
  for (std::size_t i = 0; i < in.parts.size(); ++i) {
    std::vector<std::string> path{"serpentine"};
    path.insert(path.end(), in.parts[i].path.begin(), in.parts[i].path.end() - 1);
    path.push_back(in.parts[i].name);  // a part's own node is named as the part
    EXPECT_EQ(back.parts[i].path, path) << in.parts[i].name;
    EXPECT_EQ(back.parts[i].name, in.parts[i].name);
    ASSERT_EQ(back.parts[i].mesh.positions.size(), in.parts[i].mesh.positions.size());
    const Vec3& p = in.parts[i].mesh.positions.back();  // in place, to float precision
    EXPECT_LT((back.parts[i].mesh.positions.back() - p).norm(), 1e-6 * std::max(1.0, p.norm()));
  }
}

}  // namespace
}  // namespace serpentine
