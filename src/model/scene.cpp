// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/model/scene.h"

#include <Eigen/Geometry>

#include <cctype>
#include <cmath>
#include <map>

#include "serpentine/core/atomic_write.h"
#include "serpentine/core/json_field.h"

namespace serpentine {
namespace {

/// Every object of the scene file and the keys it accepts; `[]` marks the elements of an array.
const std::map<std::string, std::set<std::string>>& blocks() {
  static const std::map<std::string, std::set<std::string>> table{
      {"",
       {"camera", "image", "curve", "layers", "sections", "tube", "output", "structure", "context", "sculpt",
        "deform", "cross_section"}},
      {"camera", {"position", "look_at", "up", "fov_deg"}},
      {"image", {"width", "height"}},
      {"curve",
       {"box", "grid", "start", "end", "exclude", "move", "depth", "degree", "turn_weight_135", "weights",
        "start_tangent", "end_tangent", "time_limit_s", "cap_facing", "cap_facing_deg"}},
      {"curve.move[]", {"node", "to"}},
      {"curve.depth", {"spacing", "change", "offset"}},
      {"curve.weights[]", {"node", "weight"}},
      {"layers[]", {"name", "radius", "color", "metallic", "roughness"}},
      {"sections[]", {"length", "source", "level", "radius", "color", "strip", "cap"}},
      {"sections[].cap", {"scale", "tilt_deg"}},
      {"tube", {"segments", "on_overlap"}},
      {"output", {"gltf", "glb", "obj", "still", "up"}},
      {"output.still", {"spp", "width", "frame", "outline", "crease_deg", "depth_cue", "ground"}},
      {"structure", {"volume",     "mesh",        "units",     "axis",       "ends",  "node",   "scale",
                     "label_file", "label_table", "labels",    "range",      "iso",   "box",    "box_units",
                     "level",      "voxel_size",  "smoothing", "adaptivity", "color", "opacity"}},
      {"cross_section", {"image", "pixel_size", "voxel_size", "roll_deg", "adaptivity"}},
      {"deform",
       {"attach", "reverse", "preserve_volume", "roll_deg", "skeleton", "levels", "strip_labels", "fit",
        "compare"}},
      {"sculpt",
       {"volume", "grid", "forbidden", "only", "background", "radius", "threshold", "cutoff", "smoothing",
        "strokes"}},
      {"sculpt.strokes[]", {"tool", "center", "polygon", "path", "radius_px", "depth", "layer_spacing"}},
      {"context",
       {"volume", "mesh", "units", "label_file", "label_table", "labels", "range", "iso", "level",
        "voxel_size", "smoothing", "adaptivity", "color", "opacity"}},
  };
  return table;
}

const std::set<std::string>& keys(const std::string& block) { return blocks().at(block); }

Cell read_cell(const JsonField& f, const CurveParams& c) {
  f.array(2, 2);
  return {f[0].integer(0, c.rows - 1), f[1].integer(0, c.cols - 1)};
}

Camera read_camera(const JsonField& f) {
  f.object(keys("camera"));
  Camera cam;
  if (f.has("position")) cam.position = f["position"].vec3();
  if (f.has("look_at")) cam.look_at = f["look_at"].vec3();
  if (f.has("up")) cam.up = f["up"].vec3();
  if (f.has("fov_deg")) cam.fov_deg = f["fov_deg"].number(1, 179);
  if (!((cam.look_at - cam.position).norm() > 0))
    f["look_at"].fail("a point other than camera.position expected");
  if (!(cam.forward().cross(cam.up).norm() > 1e-6))
    f["up"].fail("a direction not parallel to the view direction expected");
  return cam;
}

void read_depth(const JsonField& f, CurveParams& c) {
  f.object(keys("curve.depth"));
  if (f.has("spacing"))
    c.spacing = f["spacing"].one_of({"log", "uniform"}) == "log" ? DepthSpacing::log : DepthSpacing::uniform;
  if (f.has("change")) c.depth_change = f["change"].number(0, 1e9, true);
  if (f.has("offset")) c.depth_offset = f["offset"].number(0, 1e9, true);
  if (c.spacing == DepthSpacing::log && !(c.depth_change > 1))
    f["change"].fail("> 1 expected for logarithmic spacing");
}

std::optional<Vec3> read_tangent(const JsonField& f) {
  if (f.is_null()) return std::nullopt;
  const Vec3 t = f.vec3();
  if (!(t.norm() > 0)) f.fail("a non-zero direction [x, y, z] or null expected");
  return t;
}

CurveParams read_curve(const JsonField& f) {
  f.object(keys("curve"));
  CurveParams c;
  const JsonField box = f["box"];
  box.array(4, 4);
  c.box = {box[0].number(-1e7, 1e7), box[1].number(-1e7, 1e7), box[2].number(-1e7, 1e7),
           box[3].number(-1e7, 1e7)};
  if (!(c.box.x1 > c.box.x0 && c.box.y1 > c.box.y0))
    box.fail("[x0, y0, x1, y1] with x0 < x1 and y0 < y1 expected");
  const JsonField grid = f["grid"];
  grid.array(2, 2);
  c.rows = grid[0].integer(1, 64);
  c.cols = grid[1].integer(1, 64);
  c.start_px = f["start"].vec2();
  c.end_px = f["end"].vec2();
  if (f.has("exclude"))
    for (std::size_t i = 0, n = f["exclude"].array(0, 4096); i < n; ++i)
      c.exclude.push_back(read_cell(f["exclude"][i], c));
  if (f.has("move"))
    for (std::size_t i = 0, n = f["move"].array(0, 4096); i < n; ++i) {
      const JsonField m = f["move"][i];
      m.object(keys("curve.move[]"));
      c.moves.push_back({read_cell(m["node"], c), m["to"].vec2()});
    }
  if (f.has("depth")) read_depth(f["depth"], c);
  if (f.has("degree")) c.degree = f["degree"].integer(1, 5);
  if (f.has("turn_weight_135")) c.turn_weight_135 = f["turn_weight_135"].number(0, 1e6, true);
  if (f.has("weights"))
    for (std::size_t i = 0, n = f["weights"].array(0, 4096); i < n; ++i) {
      const JsonField w = f["weights"][i];
      w.object(keys("curve.weights[]"));
      c.weights.push_back({read_cell(w["node"], c), w["weight"].number(0, 1e6, true)});
    }
  if (f.has("start_tangent")) c.start_tangent = read_tangent(f["start_tangent"]);
  if (f.has("end_tangent")) c.end_tangent = read_tangent(f["end_tangent"]);
  if (f.has("time_limit_s")) c.time_limit_s = f["time_limit_s"].number(0, 1e6);
  if (f.has("cap_facing")) c.cap_facing = f["cap_facing"].boolean();
  if (f.has("cap_facing_deg")) c.cap_facing_deg = f["cap_facing_deg"].number(1, 90);
  return c;
}

/// A colour: "#rrggbb" (sRGB, as colour pickers show it) or [r, g, b] linear factors in [0, 1].
Color read_color(const JsonField& f) {
  Color c;
  if (f.json().is_string()) {
    const auto hex = parse_hex_color(f.json().get<std::string>());
    if (!hex) f.fail("\"#rrggbb\" or [r, g, b] expected");
    return *hex;
  }
  f.array(3, 3);
  c.r = f[0].number(0, 1), c.g = f[1].number(0, 1), c.b = f[2].number(0, 1);
  return c;
}

LayerParams read_layer(const JsonField& f) {
  f.object(keys("layers[]"));
  LayerParams l;
  if (!f["name"].json().is_string() || f["name"].json().get<std::string>().empty())
    f["name"].fail("a non-empty name expected");
  l.name = l.material.name = f["name"].json().get<std::string>();
  l.radius = f["radius"].number(0, 1e9, true);
  if (f.has("color")) l.material.base_color = read_color(f["color"]);
  if (f.has("metallic")) l.material.metallic = f["metallic"].number(0, 1);
  if (f.has("roughness")) l.material.roughness = f["roughness"].number(0, 1);
  return l;
}

SectionParams read_section(const JsonField& f, bool layered) {
  f.object(keys("sections[]"));
  SectionParams s;
  if (f.has("length")) s.length = f["length"].number(0, 1e9, true);
  if (f.has("source"))
    s.source = f["source"].choice<SectionSource>({{"tube", SectionSource::tube},
                                                  {"structure", SectionSource::structure},
                                                  {"image", SectionSource::image}});
  if (f.has("level")) {
    if (s.source != SectionSource::structure)
      f["level"].fail("only used when the section's source is \"structure\"");
    s.level = f["level"].integer(0, 6);
  }
  if (layered && (f.has("radius") || f.has("color")))
    f[f.has("radius") ? "radius" : "color"].fail(
        "not used when the scene has layers (each layer has its own)");
  if (!layered && f.has("strip") && s.source == SectionSource::tube)
    f["strip"].fail("only used when the scene has layers, or by image and structure sections");
  if (f.has("radius")) s.radius = f["radius"].number(0, 1e9, true);
  if (f.has("color")) s.color = read_color(f["color"]);
  if (f.has("strip")) s.strip = f["strip"].integer(0, 255);
  if (f.has("cap")) {
    const JsonField cap = f["cap"];
    cap.object(keys("sections[].cap"));
    if (cap.has("scale")) s.cap.scale = cap["scale"].number(1, 100);
    if (cap.has("tilt_deg")) s.cap.tilt_deg = cap["tilt_deg"].number(0, 90);
  }
  return s;
}

// A file path, relative to the scene file's directory.
std::string read_path(const JsonField& f, const std::string& source) {
  if (!f.json().is_string() || f.json().get<std::string>().empty()) f.fail("a file path expected");
  const std::filesystem::path p = f.json().get<std::string>();
  if (p.is_absolute()) return p.string();
  return (std::filesystem::path(source).parent_path() / p).lexically_normal().string();
}

VolumeSurfaceParams read_volume_surface(const JsonField& f, const std::string& block,
                                        const std::string& source, const VolumeSurfaceParams* fallback) {
  f.object(keys(block));
  VolumeSurfaceParams v;
  if (f.has("mesh")) {
    if (f.has("volume")) f["mesh"].fail("a mesh or a volume expected, not both");
    v.mesh = read_path(f["mesh"], source);
    for (const char* k : {"label_file", "label_table", "labels", "range", "iso", "box", "box_units", "level"})
      if (f.has(k)) f[k].fail("not used for a mesh structure");
  }
  if (f.has("node")) {
    if (v.mesh.empty()) f["node"].fail("only used with mesh (the name of a node, object or group in it)");
    v.node = f["node"].text();
  }
  if (f.has("scale")) v.scale = f["scale"].number(0, 1000, true);
  if (f.has("units")) {
    if (v.mesh.empty()) f["units"].fail("only used with mesh (a volume's spacing gives its unit)");
    std::string ext = std::filesystem::path(v.mesh).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".gltf" || ext == ".glb") f["units"].fail("not used for glTF (metres by its specification)");
    v.mesh_mm_per_unit = f["units"].choice<double>({{"mm", 1.0}, {"cm", 10.0}, {"m", 1000.0}, {"in", 25.4}});
  }
  if (f.has("axis")) {
    if (v.mesh.empty()) f["axis"].fail("only used with mesh (a volume's skeleton is computed)");
    f["axis"].array(2, 2);
    v.axis = std::make_pair(f["axis"][0].vec3(), f["axis"][1].vec3());
    if (!((v.axis->second - v.axis->first).norm() > 0)) f["axis"].fail("two different points expected");
  }
  if (f.has("ends")) {
    if (block != "structure") f["ends"].fail("only used for the structure");
    if (f.has("axis")) f["ends"].fail("not used with axis (a straight skeleton has its ends)");
    f["ends"].array(2, 2);
    v.ends = std::make_pair(f["ends"][0].vec3(), f["ends"][1].vec3());
    if (!((v.ends->second - v.ends->first).norm() > 0)) f["ends"].fail("two different points expected");
  }
  if (!v.mesh.empty()) {
    if (f.has("voxel_size")) v.voxel_size = f["voxel_size"].number(0, 1e6);
    if (f.has("color")) v.color = read_color(f["color"]);
    v.opacity = f.has("opacity") ? f["opacity"].number(0, 1, true) : block == "context" ? 0.3 : 1.0;
    return v;
  }
  if (f.has("volume"))
    v.volume = read_path(f["volume"], source);
  else if (fallback)
    v.volume = fallback->volume, v.label_file = fallback->label_file, v.label_table = fallback->label_table;
  else
    f["volume"].fail("the volume file is required (the context defaults to the structure's)");
  if (f.has("label_file")) v.label_file = read_path(f["label_file"], source);
  if (f.has("label_table")) v.label_table = read_path(f["label_table"], source);
  int modes = 0;
  if (f.has("labels")) {
    ++modes;
    const JsonField l = f["labels"];
    for (std::size_t i = 0, n = l.array(1, 256); i < n; ++i) {
      const auto& item = l[i].json();
      if (item.is_number_integer())
        v.labels.push_back(std::to_string(l[i].integer(0, 16777215)));
      else if (item.is_string() && !item.get<std::string>().empty())
        v.labels.push_back(item.get<std::string>());
      else
        l[i].fail("a label id (integer) or a label name (string) expected");
    }
  }
  if (f.has("range")) {
    ++modes;
    f["range"].array(2, 2);
    v.range = std::make_pair(f["range"][0].number(-1e30, 1e30), f["range"][1].number(-1e30, 1e30));
    if (!(v.range->first <= v.range->second)) f["range"].fail("[lo, hi] with lo <= hi expected");
  }
  if (f.has("iso")) ++modes, v.iso = f["iso"].number(-1e30, 1e30);
  if (modes != 1) f.fail("exactly one of labels, range or iso expected");
  if (f.has("box")) {
    f["box"].array(6, 6);
    std::array<double, 6> b;
    for (std::size_t i = 0; i < 6; ++i) b[i] = f["box"][i].number(-1e9, 1e9);
    for (int a = 0; a < 3; ++a)
      if (!(b[a] <= b[a + 3]))
        f["box"].fail("[x0, y0, z0, x1, y1, z1] with x0 <= x1, y0 <= y1, z0 <= z1 expected");
    v.box = b;
  }
  if (f.has("box_units")) v.box_voxels = f["box_units"].one_of({"mm", "voxels"}) == "voxels";
  if (f.has("level")) v.level = f["level"].integer(0, 6);
  if (f.has("voxel_size")) v.voxel_size = f["voxel_size"].number(0, 1e6);
  if (f.has("smoothing")) v.smoothing = f["smoothing"].integer(0, 20);
  if (f.has("adaptivity")) v.adaptivity = f["adaptivity"].number(0, 1);
  if (f.has("color")) v.color = read_color(f["color"]);
  if (f.has("opacity"))
    v.opacity = f["opacity"].number(0, 1, true);
  else
    v.opacity = block == "context" ? 0.3 : 1.0;
  return v;
}

SculptParams read_sculpt(const JsonField& f, const Scene& scene) {
  f.object(keys("sculpt"));
  SculptParams p;
  if (f.has("volume")) {
    p.volume = read_path(f["volume"], scene.source);
  } else {
    for (const auto* v : {&scene.context, &scene.structure})
      if (p.volume.empty() && *v) p.volume = (*v)->label_file.empty() ? (*v)->volume : (*v)->label_file;
    if (p.volume.empty())
      f["volume"].fail("the label volume to sculpt is required (no context or structure gives one)");
  }
  auto ids = [&](const char* key, std::vector<int>& out) {
    if (!f.has(key)) return;
    for (std::size_t i = 0, n = f[key].array(1, 256); i < n; ++i)
      out.push_back(f[key][i].integer(0, 16777215));
  };
  ids("forbidden", p.forbidden);
  ids("only", p.only);
  if (f.has("background")) p.background.clear();
  ids("background", p.background);
  if (f.has("radius")) p.radius = f["radius"].number(0, 1e6, true);
  if (f.has("threshold")) p.threshold = f["threshold"].number(0, 1, true);
  if (f.has("cutoff")) p.cutoff = f["cutoff"].number(0, 1, true);
  if (!(p.cutoff < p.threshold)) f["cutoff"].fail("a cutoff below the threshold expected");
  if (p.threshold >= 1) f["threshold"].fail("a threshold below 1 expected (a footprint peaks at 1)");
  if (f.has("grid")) p.grid = read_path(f["grid"], scene.source);
  if (f.has("smoothing")) p.smoothing = f["smoothing"].integer(0, 50);
  // A saved sculpt may stand alone; without one there must be something to do.
  if (!p.grid.empty() && !f.has("strokes")) return p;
  const JsonField strokes = f["strokes"];
  for (std::size_t i = 0, n = strokes.array(p.grid.empty() ? 1 : 0, 10000); i < n; ++i) {
    const JsonField st = strokes[i];
    st.object(keys("sculpt.strokes[]"));
    SculptStrokeParams s;
    if (st.has("tool"))
      s.tool = st["tool"].choice<StrokeTool>(
          {{"drill", StrokeTool::drill}, {"peel", StrokeTool::peel}, {"laser", StrokeTool::laser}});
    if (s.tool == StrokeTool::laser) {
      for (std::size_t k = 0, m = st["path"].array(1, 100000); k < m; ++k)
        s.path.push_back(st["path"][k].vec2());
    } else if (st.has("polygon")) {
      for (std::size_t k = 0, m = st["polygon"].array(3, 100000); k < m; ++k)
        s.polygon.push_back(st["polygon"][k].vec2());
    } else {
      s.center = st["center"].vec2();
    }
    if (st.has("radius_px")) s.radius_px = st["radius_px"].number(0, 1e5, true);
    if (st.has("depth")) s.depth = st["depth"].number(0, 1e6);
    if (st.has("layer_spacing")) s.layer_spacing = st["layer_spacing"].number(0, 1e6);
    p.strokes.push_back(s);
  }
  return p;
}

OutputParams read_output(const JsonField& f) {
  f.object(keys("output"));
  OutputParams o;
  if (f.has("gltf")) o.gltf = f["gltf"].boolean();
  if (f.has("glb")) o.glb = f["glb"].boolean();
  if (f.has("obj")) o.obj = f["obj"].boolean();
  if (f.has("still")) {
    const JsonField st = f["still"];
    if (st.json().is_boolean()) {
      o.still = st.boolean();
    } else {
      st.object(keys("output.still"));
      if (st.has("spp")) o.spp = st["spp"].integer(1, 4096);
      if (st.has("width")) o.width = st["width"].integer(16, 16384);
      if (st.has("frame")) o.fit = st["frame"].one_of({"fit", "scene"}) == "fit";
      // The looks: a number, or true for the defaults of docs/scene.md.
      auto strength = [&](const char* key, double if_true, double hi) {
        const JsonField v = st[key];
        return v.json().is_boolean() ? (v.boolean() ? if_true : 0.0) : v.number(0, hi);
      };
      if (st.has("outline")) o.look.outline_px = strength("outline", kDefaultOutlinePx, kMaxOutlinePx);
      if (st.has("crease_deg")) o.look.crease_deg = st["crease_deg"].number(0, 180);
      if (st.has("depth_cue")) o.look.depth_cue = strength("depth_cue", kDefaultDepthCue, 1);
      if (st.has("ground")) o.look.ground = strength("ground", kDefaultGround, 1);
    }
  }
  if (f.has("up")) o.up_from_camera = f["up"].one_of({"camera", "scene"}) == "camera";
  return o;
}

}  // namespace

std::vector<double> Scene::section_lengths() const {
  std::vector<double> l;
  for (const auto& s : sections) l.push_back(s.length);
  return l;
}

Scene parse_scene(const std::string& text, const std::string& source) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // Byte offset to line and column.
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n')
        ++line, col = 1;
      else
        ++col;
    }
    throw InputError(source, "line " + std::to_string(line) + ", column " + std::to_string(col),
                     "valid JSON expected");
  } catch (const nlohmann::json::exception& e) {
    // A number too large for any type (out_of_range 406), found by the fuzz harness of the raw header.
    throw InputError(source, "json", std::string("valid JSON expected: ") + e.what());
  }
  const JsonField root(doc, "", source);
  root.object(keys(""));
  Scene scene;
  scene.source = source;
  if (root.has("camera")) scene.camera = read_camera(root["camera"]);
  if (root.has("image")) {
    const JsonField im = root["image"];
    im.object(keys("image"));
    if (im.has("width")) scene.image.width = im["width"].integer(1, 16384);
    if (im.has("height")) scene.image.height = im["height"].integer(1, 16384);
  }
  scene.curve = read_curve(root["curve"]);
  if (root.has("layers"))
    for (std::size_t i = 0, n = root["layers"].array(1, 64); i < n; ++i) {
      scene.layers.push_back(read_layer(root["layers"][i]));
      if (i > 0 && !(scene.layers[i].radius < scene.layers[i - 1].radius))
        root["layers"][i]["radius"].fail(
            "a radius smaller than the layer outside it expected (layers are listed outermost first)");
      for (std::size_t j = 0; j < i; ++j)
        if (scene.layers[j].name == scene.layers[i].name)
          root["layers"][i]["name"].fail("a name not used by another layer expected");
    }
  if (root.has("sections"))
    for (std::size_t i = 0, n = root["sections"].array(1, 64); i < n; ++i) {
      scene.sections.push_back(read_section(root["sections"][i], !scene.layers.empty()));
      const auto& strip = scene.sections.back().strip;
      if (strip && !scene.layers.empty() && *strip >= int(scene.layers.size()))
        root["sections"][i]["strip"].fail("fewer than the " + std::to_string(scene.layers.size()) +
                                          " layers expected");
    }
  if (scene.sections.empty()) scene.sections.emplace_back();
  if (root.has("tube")) {
    const JsonField t = root["tube"];
    t.object(keys("tube"));
    if (t.has("segments")) scene.tube.segments = t["segments"].integer(8, 512);
    if (t.has("on_overlap"))
      scene.tube.on_overlap = t["on_overlap"].choice<OverlapPolicy>(
          {{"fail", OverlapPolicy::fail}, {"shrink", OverlapPolicy::shrink}, {"warn", OverlapPolicy::warn}});
  }
  if (root.has("output")) scene.output = read_output(root["output"]);
  if (root.has("structure"))
    scene.structure = read_volume_surface(root["structure"], "structure", source, nullptr);
  if (root.has("context"))
    scene.context = read_volume_surface(root["context"], "context", source,
                                        scene.structure ? &*scene.structure : nullptr);
  if (root.has("sculpt")) {
    if (scene.context && !scene.context->mesh.empty())
      root["sculpt"].fail("a volume context expected (sculpting cuts a label volume, not a mesh)");
    scene.sculpt = read_sculpt(root["sculpt"], scene);
  }
  if (root.has("deform")) {
    const JsonField d = root["deform"];
    d.object(keys("deform"));
    if (d.has("attach")) scene.deform.attach = d["attach"].boolean();
    if (d.has("reverse")) scene.deform.reverse = d["reverse"].boolean();
    if (d.has("preserve_volume")) scene.deform.preserve_volume = d["preserve_volume"].boolean();
    if (d.has("roll_deg")) scene.deform.roll_deg = d["roll_deg"].number(-36000, 36000);
    if (d.has("skeleton"))
      scene.deform.skeleton = d["skeleton"].choice<SkeletonChoice>(
          {{"thinning", SkeletonChoice::thinning}, {"mcf", SkeletonChoice::mcf}});
    if (d.has("levels")) scene.deform.levels = d["levels"].integer(0, 6);
    if (d.has("fit"))
      scene.deform.fit = d["fit"].choice<OverlapPolicy>(
          {{"fail", OverlapPolicy::fail}, {"shrink", OverlapPolicy::shrink}, {"warn", OverlapPolicy::warn}});
    if (d.has("compare")) scene.deform.compare = d["compare"].boolean();
    if (d.has("strip_labels")) {
      scene.deform.strip_labels = d["strip_labels"].boolean();
      if (scene.deform.strip_labels && (!scene.structure || scene.structure->labels.size() < 2))
        d["strip_labels"].fail("a structure of two or more labels expected (listed outermost first)");
    }
    if (scene.deform.skeleton == SkeletonChoice::thinning && scene.structure &&
        !scene.structure->mesh.empty())
      d["skeleton"].fail("\"mcf\" expected for a mesh structure (thinning needs a volume)");
  }
  if (root.has("cross_section")) {
    const JsonField c = root["cross_section"];
    c.object(keys("cross_section"));
    CrossSectionParams p;
    p.image = read_path(c["image"], source);
    p.pixel_size = c["pixel_size"].number(0, 1e6, true);
    if (c.has("voxel_size")) p.voxel_size = c["voxel_size"].number(0, 1e6);
    if (c.has("roll_deg")) p.roll_deg = c["roll_deg"].number(-36000, 36000);
    if (c.has("adaptivity")) p.adaptivity = c["adaptivity"].number(0, 1);
    scene.cross_section = p;
  }
  for (std::size_t i = 0; i < scene.sections.size(); ++i)
    if (scene.sections[i].source == SectionSource::image && !scene.cross_section)
      root["sections"][i]["source"].fail("a cross_section block (the image to sweep) expected");
  for (std::size_t i = 0; i < scene.sections.size(); ++i)
    if (scene.sections[i].source == SectionSource::structure && scene.sections[i].strip &&
        !scene.deform.strip_labels)
      root["sections"][i]["strip"].fail("only used with deform.strip_labels");
  // Structure sections: a structure to fill them, one after another.
  int first = -1, last = -1;
  for (std::size_t i = 0; i < scene.sections.size(); ++i)
    if (scene.sections[i].source == SectionSource::structure) {
      if (!scene.structure) root["sections"][i]["source"].fail("a structure block to deform expected");
      if (last >= 0 && last != int(i) - 1)
        root["sections"][i]["source"].fail("structure sections one after another expected");
      if (first < 0) first = int(i);
      last = int(i);
    }
  if (scene.context && scene.structure && !scene.structure->mesh.empty() && !root["context"].has("volume") &&
      !root["context"].has("mesh"))
    root["context"].fail("a volume or a mesh expected (the structure is a mesh)");
  return scene;
}

bool Scene::has_sections(SectionSource kind) const {
  return std::any_of(sections.begin(), sections.end(),
                     [&](const SectionParams& s) { return s.source == kind; });
}

namespace {

// Runs `f`, attributing its InputError to the scene file and its field to the curve block.
template <class F>
auto in_curve_block(const Scene& scene, F f) {
  auto qualified = [](const std::string& field) {
    return field.rfind("sections", 0) == 0 ? field : "curve." + field;
  };
  try {
    return f();
  } catch (const InfeasibleError& e) {
    throw InfeasibleError(scene.source, qualified(e.field()), e.expected());
  } catch (const InputError& e) {
    throw InputError(scene.source, qualified(e.field()), e.expected());
  }
}

}  // namespace

PathResult solve_scene_path(const Scene& scene, Progress* progress) {
  return in_curve_block(scene, [&] { return solve_curve_path(scene.curve, progress); });
}

SnakingCurve make_scene_curve(const Scene& scene, const CurveParams& params, const PathResult& path) {
  // The caps the curve turns toward the eye: their tilts, and the thickest tube cap (a structure's or
  // a cross-section image's thickness is not known yet; its turns take their length from the curve's).
  CurveParams p = params;
  p.cap_tilt_deg.clear();
  p.cap_radius.resize(scene.sections.size(), 0.0);
  p.section_radius.resize(scene.sections.size(), 0.0);
  for (std::size_t k = 0; k < scene.sections.size(); ++k) {
    const SectionParams& sp = scene.sections[k];
    p.cap_tilt_deg.push_back(sp.cap.tilt_deg);
    if (sp.source != SectionSource::tube) continue;
    const double r = scene.layers.empty() ? sp.radius : scene.layers.front().radius;
    p.section_radius[k] = std::max(p.section_radius[k], r);
    p.cap_radius[k] = std::max(p.cap_radius[k], r * sp.cap.scale);
  }
  return in_curve_block(scene, [&] {
    return build_snaking_curve(p, scene.camera, scene.image, scene.section_lengths(), path);
  });
}

SnakingCurve make_scene_curve(const Scene& scene, Progress* progress) {
  return make_scene_curve(scene, scene.curve, solve_scene_path(scene, progress));
}

std::vector<std::string> scene_fields() {
  std::vector<std::string> out;
  for (const auto& [block, names] : blocks())
    for (const auto& k : names) out.push_back(block.empty() ? k : block + "." + k);
  return out;
}

Scene load_scene(const std::filesystem::path& path) { return parse_scene(read_file(path), path.string()); }

}  // namespace serpentine
