// SPDX-License-Identifier: GPL-3.0-or-later
// The scene pipeline in-process: build_illustration() on the samples, checked against figures
// derived independently of the pipeline (the scene's own sections and layers, the tube stage run
// alone, the mesh's own topology), and illustration_files() against the report it writes.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/exporters/gltf.h"
#include "serpentine/model/assembly.h"
#include "serpentine/pipeline/illustration.h"
#include "serpentine/pipeline/steps.h"

namespace serpentine {
namespace {

const std::string kSamples = SERPENTINE_SAMPLES_DIR;

Scene sample(const std::string& name, bool still = false) {
  Scene s = load_scene(kSamples + "/" + name);
  s.output.still = still;
  return s;
}

std::vector<std::string> part_names(const Assembly& a) {
  std::vector<std::string> out;
  for (const Part& p : a.parts) out.push_back(p.name);
  return out;
}

TEST(Pipeline, TheDemoIsTheTubeStageWithOnePartPerSectionLayer) {
  const Scene scene = sample("demo_coax.json");
  const Illustration ill = build_illustration(scene);
  // A second route to the same parts: the curve and the tube stage run alone.
  const TubeAssembly tubes = make_tube_assembly(scene, make_scene_curve(scene));
  EXPECT_EQ(part_names(ill.assembly), part_names(tubes.assembly));
  // Four layers stripped one per section: 4 + 3 + 2 + 1 parts.
  EXPECT_EQ(ill.assembly.parts.size(), 10u);
  for (const Part& p : ill.assembly.parts) {
    EXPECT_TRUE(inspect_topology(p.mesh, 1e-6).watertight()) << p.name;
    EXPECT_GT(signed_volume(p.mesh), 0) << p.name;
  }
  EXPECT_EQ(ill.report.triangles, tubes.assembly.triangle_count());
  EXPECT_EQ(ill.report.parts, ill.assembly.parts.size());
  EXPECT_EQ(ill.report.curve.path_nodes, std::size_t(scene.curve.rows * scene.curve.cols));
  EXPECT_TRUE(ill.report.curve.optimal);
  EXPECT_TRUE(ill.report.tube.clearance.clear());
  EXPECT_FALSE(ill.report.deformation);
  EXPECT_FALSE(ill.report.cross_section);
  EXPECT_TRUE(ill.grids.empty());
}

TEST(Pipeline, FilesHoldTheReportOfWhatTheyHold) {
  Scene scene = sample("fig3_7a_grid_3x3.json");
  const Illustration ill = build_illustration(scene);
  const OutputSet files = illustration_files(ill, "out", "fig");
  std::set<std::string> names;
  for (const auto& p : files.paths()) names.insert(p.filename().string());
  const std::set<std::string> want{"fig.gltf", "fig.bin",  "fig.glb",    "fig.obj",
                                   "fig.mtl",  "path.svg", "report.json"};
  EXPECT_EQ(names, want);
}

TEST(Pipeline, TheVesselSectionsAreLaidAlongTheCurveAndMeetWithoutAGap) {
  const Scene scene = sample("bent_vessel_sections.json");
  const Illustration ill = build_illustration(scene);
  ASSERT_TRUE(ill.report.deformation);
  const DeformationFigures& d = *ill.report.deformation;
  // One deformed part per structure section, at its own pyramid level (finest nearest the viewer).
  const auto [first, last] = structure_sections(scene.sections);
  ASSERT_EQ(d.sections.size(), last - first + 1);
  for (std::size_t i = 1; i < d.sections.size(); ++i) {
    EXPECT_GE(d.sections[i - 1].level, d.sections[i].level);
    // The seam: each section starts where the previous one ended, on the same curve.
    EXPECT_NEAR(d.sections[i].s0, d.sections[i - 1].s1, 1e-9);
  }
  for (const DeformedSectionFigures& s : d.sections) EXPECT_TRUE(s.watertight) << s.layer << " " << s.section;
  // The two deformations agree (docs/deformation.md: within two voxels on this sample).
  EXPECT_LT(d.hausdorff_voxels, 2.0);
  EXPECT_TRUE(d.attached);
  // The curve starts at the skeleton's start: the structure is lifted out of its own place.
  EXPECT_LT((ill.curve.nurbs.point(ill.curve.nurbs.u_min()) - d.skeleton_start).norm(), 1e-6);
  ASSERT_TRUE(ill.deformed_grid && ill.deformed_vertices);
  EXPECT_TRUE(inspect_topology(*ill.deformed_vertices, 1e-6).watertight());
  // The .vdb: the context's level set, then one per deformed section.
  EXPECT_EQ(ill.grids.size(), ill.report.volume.size() + d.sections.size());
}

TEST(Pipeline, ReportJsonHasTheFiguresOfTheTypedReport) {
  const Scene scene = sample("fig6_1_four_sections.json");
  const Illustration ill = build_illustration(scene);
  const auto j = nlohmann::json::parse(report_json(ill.report));
  EXPECT_EQ(j["counts"]["triangles"].get<std::size_t>(), ill.assembly.triangle_count());
  EXPECT_EQ(j["curve"]["grid"][0].get<int>(), scene.curve.rows);
  EXPECT_EQ(j["tube"]["parts"].size(), ill.report.tube.parts.size());
  EXPECT_TRUE(j["volume"].is_null());
  EXPECT_TRUE(j["deformation"].is_null());
  EXPECT_DOUBLE_EQ(j["curve"]["total_turn_deg"].get<double>(), ill.report.curve.total_turn_deg);
}

// A closed box [0, size] x [0, size / 4] x [0, size / 4], in the caller's unit.
TriangleMesh box(double size) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.emplace_back(i & 1 ? size : 0, i & 2 ? size / 4 : 0, i & 4 ? size / 4 : 0);
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

TEST(Pipeline, AMeshStructureKeepsTheSizeItHasInItsOwnUnit) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "serpentine_units_test";
  std::filesystem::create_directories(dir);
  // A 1 m box as glTF (metres by its specification) and as OBJ in centimetres.
  Assembly a;
  a.metres_per_unit = 1;
  a.parts.push_back({"box", box(1.0), {}, {}});
  const std::filesystem::path glb = dir / "box.glb", obj = dir / "box.obj";
  write_file_atomically(glb, write_glb(a));
  std::string text;
  for (const Vec3& p : box(100.0).positions)
    text += "v " + std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) + "\n";
  for (const auto& t : box(100.0).triangles)
    text += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " +
            std::to_string(t[2] + 1) + "\n";
  write_file_atomically(obj, text);
  for (const auto& [file, units] : {std::pair{glb, 0.0}, std::pair{obj, 10.0}}) {
    VolumeSurfaceParams p;
    p.mesh = file.string();
    p.mesh_mm_per_unit = units;
    p.axis = std::make_pair(Vec3(0, 125, 125), Vec3(1000, 125, 125));  // scene units: millimetres
    const StructureSource s = prepare_structure(p, DeformParams{}, "units.json", Vec3(2000, 125, 125));
    const auto [lo, hi] = bounds(s.mesh);
    EXPECT_NEAR((hi - lo).x(), 1000, 1e-3) << file;  // 1 m is 1000 scene millimetres
    EXPECT_NEAR((hi - lo).y(), 250, 1e-3) << file;
  }
  // A metre-sized part written to glTF is a metre wide there (the scene's millimetres to metres).
  Assembly scene_units;
  scene_units.parts.push_back({"box", box(1000.0), {}, {}});
  const Assembly back = read_gltf_bytes(write_glb(scene_units), "box.glb");
  const auto [lo, hi] = back.bounds();
  EXPECT_NEAR((hi - lo).x(), 1.0, 1e-6);
  // glTF has its own unit: `structure.units` on one is refused.
  try {
    nlohmann::json j = nlohmann::json::parse(read_file(kSamples + "/mesh_stem_deform.json"));
    j["structure"]["mesh"] = "box.glb";
    j["structure"]["units"] = "cm";
    parse_scene(j.dump(), "s.json");
    FAIL() << "units accepted on a glTF mesh";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "structure.units");
  }
  std::filesystem::remove_all(dir);
}

TEST(Pipeline, BadInputNamesTheSceneFile) {
  Scene scene = sample("demo_coax.json");
  scene.curve.exclude = {make_scene_curve(scene).start};  // the start node excluded
  try {
    build_illustration(scene);
    FAIL() << "an infeasible grid built";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), scene.source);
    EXPECT_EQ(e.field().rfind("curve.", 0), 0u) << e.what();
  }
  BuildOptions deform_only;
  deform_only.deform_only = true;
  EXPECT_THROW(build_illustration(sample("demo_coax.json"), deform_only), InputError);
}

}  // namespace
}  // namespace serpentine
