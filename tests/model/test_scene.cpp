// SPDX-License-Identifier: GPL-3.0-or-later
// Scene parsing: every sample parses and builds; every kind of bad input names its field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "serpentine/core/error.h"
#include "serpentine/model/scene.h"

namespace serpentine {
namespace {

const char* kMinimal =
    R"({"curve": {"box": [0, 0, 400, 300], "grid": [3, 4], "start": [0, 0], "end": [400, 300]}})";

std::string error_of(const std::string& text) {
  try {
    parse_scene(text, "scene.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Scene, EverySampleParsesAndBuildsItsCurve) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(SERPENTINE_SAMPLES_DIR)) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    const Scene s = load_scene(entry.path());
    const SnakingCurve c = make_scene_curve(s);
    EXPECT_EQ(c.sections.size(), s.sections.size());
    ++count;
  }
  EXPECT_GE(count, 8);
}

TEST(Scene, DefaultsFillWhatIsLeftOut) {
  const Scene s = parse_scene(kMinimal, "x.json");
  EXPECT_EQ(s.image.width, 1280);
  EXPECT_EQ(s.curve.rows, 3);
  EXPECT_EQ(s.curve.spacing, DepthSpacing::log);
  EXPECT_EQ(s.sections.size(), 1u);
  EXPECT_TRUE(s.output.gltf);
}

TEST(Scene, ReadsEveryFieldOfTheSpecExample) {
  const Scene s = parse_scene(R"({
    "camera": {"position": [0, 0, 800], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_deg": 40},
    "image": {"width": 1280, "height": 960},
    "curve": {
      "box": [200, 150, 1080, 810], "grid": [3, 4],
      "start": [220, 170], "end": [1060, 790],
      "exclude": [[2, 3]], "move": [{"node": [0, 1], "to": [400, 160]}],
      "depth": {"spacing": "log", "change": 500, "offset": 150},
      "degree": 3, "turn_weight_135": 0.75, "weights": [{"node": [1, 1], "weight": 5}],
      "start_tangent": null, "end_tangent": [1, 0, 0]
    },
    "sections": [{"length": 0.25, "source": "tube", "radius": 14, "cap": {"scale": 1.6, "tilt_deg": 25}}],
    "output": {"gltf": true, "glb": true, "obj": true, "still": {"spp": 16}}
  })",
                              "spec.json");
  EXPECT_EQ(s.curve.exclude.size(), 1u);
  EXPECT_EQ(s.curve.moves[0].to, Vec2(400, 160));
  EXPECT_EQ(s.curve.weights[0].weight, 5);
  EXPECT_FALSE(s.curve.start_tangent.has_value());
  EXPECT_EQ(*s.curve.end_tangent, Vec3(1, 0, 0));
  EXPECT_EQ(s.sections[0].cap.tilt_deg, 25);
  EXPECT_EQ(s.output.spp, 16);
}

TEST(Scene, ErrorsNameTheFileTheFieldAndWhatWasExpected) {
  EXPECT_EQ(
      error_of(
          R"({"curve": {"box": [0, 0, 400, 300], "grid": [3, 4], "start": [0, 0], "end": [1, 1], "colour": 1}})"),
      "scene.json: curve.colour: unknown key (allowed: box, cap_facing, cap_facing_deg, degree, depth, end, "
      "end_tangent, exclude, grid, move, start, start_tangent, time_limit_s, turn_weight_135, weights)");
  EXPECT_EQ(
      error_of(R"({"curve": {"box": [0, 0, 400, 300], "grid": [3, 0], "start": [0, 0], "end": [1, 1]}})"),
      "scene.json: curve.grid[1]: an integer in [1, 64] expected, got 0");
  EXPECT_EQ(error_of(R"({"curve": {"box": [0, 0, 400, 300], "grid": [3, 4], "start": [0, 0]}})"),
            "scene.json: curve.end: required field is missing");
  EXPECT_EQ(
      error_of(R"({"curve": {"box": [400, 0, 0, 300], "grid": [3, 4], "start": [0, 0], "end": [1, 1]}})"),
      "scene.json: curve.box: [x0, y0, x1, y1] with x0 < x1 and y0 < y1 expected");
  EXPECT_EQ(
      error_of(
          R"({"curve": {"box": [0, 0, 400, 300], "grid": [3, 4], "start": [0, 0], "end": [1, 1], "exclude": [[3, 0]]}})"),
      "scene.json: curve.exclude[0][0]: an integer in [0, 2] expected, got 3");
  EXPECT_EQ(error_of(R"({"curve": {"box": [0, 0, 400, 300], "grid": [3, 4], "start": [0, 0], "end": [1, 1],
                         "depth": {"spacing": "cubic"}}})"),
            "scene.json: curve.depth.spacing: \"log\" or \"uniform\" expected");
  EXPECT_EQ(error_of(R"({"camera": {"fov_deg": "wide"}, "curve": {}})"),
            "scene.json: camera.fov_deg: a number expected, got string");
  EXPECT_EQ(error_of("{\n  \"curve\": {\n    \"grid\": [3, 4],,\n"),
            "scene.json: line 3, column 20: valid JSON expected");
  EXPECT_EQ(error_of(std::string(R"({"sections": [{"length": -1}], )") + (kMinimal + 1)),
            "scene.json: sections[0].length: a number in (0, 1000000000] expected, got -1");
  EXPECT_EQ(error_of(R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 5]}, "curve": {}})"),
            "scene.json: camera.look_at: a point other than camera.position expected");
}

// The still's looks: numbers, true for the defaults, false for none; a bad one names its field.
TEST(Scene, StillLooksAreNumbersOrTrueForTheDefaults) {
  const std::string rest = std::string(", ") + (kMinimal + 1);
  const Scene s = parse_scene(
      R"({"output": {"still": {"outline": 2.5, "crease_deg": 30, "depth_cue": true, "ground": 0.25}})" + rest,
      "scene.json");
  EXPECT_DOUBLE_EQ(s.output.look.outline_px, 2.5);
  EXPECT_DOUBLE_EQ(s.output.look.crease_deg, 30);
  EXPECT_DOUBLE_EQ(s.output.look.depth_cue, kDefaultDepthCue);
  EXPECT_DOUBLE_EQ(s.output.look.ground, 0.25);
  const Scene t =
      parse_scene(R"({"output": {"still": {"outline": true, "ground": false}})" + rest, "scene.json");
  EXPECT_DOUBLE_EQ(t.output.look.outline_px, kDefaultOutlinePx);
  EXPECT_DOUBLE_EQ(t.output.look.ground, 0);
  const Scene plain = parse_scene(kMinimal, "scene.json");
  EXPECT_EQ(plain.output.look.outline_px, 0);
  EXPECT_EQ(plain.output.look.depth_cue, 0);
  EXPECT_EQ(plain.output.look.ground, 0);
  EXPECT_EQ(error_of(R"({"output": {"still": {"depth_cue": 2}})" + rest),
            "scene.json: output.still.depth_cue: a number in [0, 1] expected, got 2");
  EXPECT_EQ(error_of(R"({"output": {"still": {"outline": "thick"}})" + rest),
            "scene.json: output.still.outline: a number expected, got string");
  EXPECT_EQ(error_of(R"({"output": {"still": {"crease_deg": -1}})" + rest),
            "scene.json: output.still.crease_deg: a number in [0, 180] expected, got -1");
}

TEST(Scene, CurveErrorsAreAttributedToTheSceneFile) {
  Scene s = parse_scene(kMinimal, "scene.json");
  s.curve.exclude = {{0, 0}};
  try {
    make_scene_curve(s);
    FAIL();
  } catch (const InfeasibleError& e) {
    EXPECT_EQ(std::string(e.what()), "scene.json: curve.start: node 0,0 is excluded");
  }
}

TEST(Scene, DocsListEveryFieldTheParserAccepts) {
  std::ifstream in(std::string(SERPENTINE_SOURCE_DIR) + "/docs/scene.md");
  ASSERT_TRUE(in) << "docs/scene.md is missing";
  std::set<std::string> documented;
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("| `", 0) == 0) documented.insert(line.substr(3, line.find('`', 3) - 3));
  const std::vector<std::string> fields = scene_fields();
  const std::set<std::string> parsed(fields.begin(), fields.end());
  for (const auto& f : parsed)
    EXPECT_TRUE(documented.count(f)) << f << " is accepted but not in docs/scene.md";
  for (const auto& f : documented)
    EXPECT_TRUE(parsed.count(f)) << f << " is in docs/scene.md but not accepted";
}

// Found by the raw-header fuzz harness: nlohmann throws out_of_range, not parse_error, for a number
// no type can hold. It is bad input like any other.
TEST(Scene, NumberTooLargeForAnyTypeIsAnInputError) {
  EXPECT_THROW(parse_scene(R"({"image": {"width": 429491e308672961}})", "scene.json"), InputError);
}

TEST(Scene, StructureAndContextBlocks) {
  const Scene s =
      parse_scene(R"({"curve": {"box": [0, 0, 300, 200], "grid": [2, 3], "start": [0, 0], "end": [300, 200]},
    "structure": {"volume": "volumes/vessel.nrrd", "label_file": "volumes/vessel_labels.nrrd", "labels": ["vessel", 3],
                  "box": [0, 0, 0, 10, 20, 30], "box_units": "voxels", "level": 1},
    "context": {"iso": 50, "opacity": 0.5}})",
                  "/data/scenes/scene.json");
  ASSERT_TRUE(s.structure && s.context);
  EXPECT_EQ(s.structure->volume, "/data/scenes/volumes/vessel.nrrd");  // relative to the scene file
  EXPECT_EQ(s.structure->labels, (std::vector<std::string>{"vessel", "3"}));
  EXPECT_TRUE(s.structure->box_voxels);
  EXPECT_EQ(s.structure->level, 1);
  EXPECT_EQ(s.context->volume, s.structure->volume);  // the context defaults to the structure's volume
  EXPECT_EQ(s.context->label_file, s.structure->label_file);
  EXPECT_EQ(s.context->level, 0);
  EXPECT_EQ(s.context->opacity, 0.5);
  EXPECT_EQ(s.structure->opacity, 1.0);
  const char* bad[] = {
      R"("structure": {"volume": "v.nrrd"})",                           // no labels, range or iso
      R"("structure": {"volume": "v.nrrd", "iso": 1, "labels": [1]})",  // two of them
      R"("structure": {"volume": "v.nrrd", "iso": 1, "box": [0, 0, 0, -1, 1, 1]})",
      R"("structure": {"volume": "v.nrrd", "iso": 1, "box_units": "cm"})",
      R"("structure": {"volume": "v.nrrd", "labels": [1.5]})",
      R"("context": {"iso": 1})",                                             // no volume, no structure
      R"("structure": {"volume": "v.nrrd", "iso": 1, "colour": "#fff000"})",  // unknown key
  };
  for (const char* b : bad) {
    const std::string text =
        std::string(
            R"({"curve": {"box": [0, 0, 300, 200], "grid": [2, 3], "start": [0, 0], "end": [300, 200]}, )") +
        b + "}";
    EXPECT_THROW(parse_scene(text, "scene.json"), InputError) << b;
  }
}

TEST(Scene, SculptBlock) {
  const std::string head =
      R"({"curve": {"box": [0, 0, 300, 200], "grid": [2, 3], "start": [0, 0], "end": [300, 200]},
         "structure": {"volume": "labels.nrrd", "labels": [2]}, )";
  const Scene s =
      parse_scene(head + R"("sculpt": {"forbidden": [2], "grid": "saved/sculpt.vdb", "smoothing": 3,
    "strokes": [{"polygon": [[0, 0], [10, 0], [5, 8]]}, {"tool": "laser", "path": [[1, 2]]}]}})",
                  "/data/scene.json");
  ASSERT_TRUE(s.sculpt);
  EXPECT_EQ(s.sculpt->volume, "/data/labels.nrrd");  // the structure's labels
  EXPECT_EQ(s.sculpt->grid, "/data/saved/sculpt.vdb");
  EXPECT_EQ(s.sculpt->smoothing, 3);
  ASSERT_EQ(s.sculpt->strokes.size(), 2u);
  EXPECT_EQ(s.sculpt->strokes[0].polygon.size(), 3u);
  // A saved sculpt alone needs no strokes; without one there must be some.
  EXPECT_TRUE(parse_scene(head + R"("sculpt": {"grid": "s.vdb"}})", "scene.json").sculpt->strokes.empty());
  EXPECT_EQ(error_of(head + R"("sculpt": {"forbidden": [2]}})"),
            "scene.json: sculpt.strokes: required field is missing");
  EXPECT_EQ(error_of(head + R"("sculpt": {"strokes": [{"polygon": [[0, 0], [1, 1]]}]}})"),
            "scene.json: sculpt.strokes[0].polygon: an array of 3 to 100000 values expected");
  EXPECT_EQ(error_of(head + R"("sculpt": {"strokes": [{"center": [0, 0]}], "smoothing": -1}})"),
            "scene.json: sculpt.smoothing: an integer in [0, 50] expected, got -1");
}

}  // namespace
}  // namespace serpentine
