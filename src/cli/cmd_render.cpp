// SPDX-License-Identifier: GPL-3.0-or-later
// serpentine render: the Embree still of a glTF file.
#include <map>
#include <memory>

#include "command.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/core/progress.h"
#include "serpentine/exporters/gltf.h"
#include "serpentine/exporters/mesh_read.h"
#include "serpentine/exporters/png.h"
#include "serpentine/render/still.h"

namespace serpentine::cli {
namespace {

struct RenderOptionsCli {
  std::string input, out, background = "#ffffff", eye, look_at;
  double fov = 0;
  int width = 0, height = 0, spp = 16;
  unsigned seed = 1;
  double ao = 1.0;
  Look look;
};

std::optional<Color> parse_background(const std::string& text) {
  if (text == "transparent") return std::nullopt;
  const auto c = parse_hex_color(text);
  if (!c)
    throw InputError("command line", "--background",
                     "\"#rrggbb\" or \"transparent\" expected, got '" + text + "'");
  return c;
}

void run_render(const RenderOptionsCli& o) {
  if (std::filesystem::path(o.out).extension() != ".png")
    throw InputError("command line", "--output", "a file ending in .png expected, got '" + o.out + "'");
  Assembly a = read_mesh_asset(o.input);
  if (!o.eye.empty()) a.camera.position = parse_vec3(o.eye, "--eye");
  if (!o.look_at.empty()) a.camera.look_at = parse_vec3(o.look_at, "--look-at");
  if (o.fov > 0) a.camera.fov_deg = o.fov;
  if (!((a.camera.look_at - a.camera.position).norm() > 0))
    throw InputError("command line", "--look-at", "a point other than the eye expected");
  StillOptions so;
  so.width = o.width;
  so.height = o.height;
  if (o.width && !o.height) so.height = int(std::lround(o.width * double(a.image.height) / a.image.width));
  if (o.height && !o.width) so.width = int(std::lround(o.height * double(a.image.width) / a.image.height));
  so.spp = o.spp;
  so.seed = o.seed;
  so.background = parse_background(o.background);
  so.ambient_occlusion = o.ao;
  so.look = o.look;
  StillStats stats;
  Progress progress("render", std::size_t(so.height ? so.height : a.image.height));
  RgbaImage img;
  try {
    img = render_still(a, so, &stats, &progress);
  } catch (const InputError& e) {
    // The still's fields are this command's options; anything else came from the file.
    static const std::map<std::string, std::string> options{
        {"size", "--width/--height"}, {"spp", "--spp"},
        {"outline", "--outline"},     {"crease_deg", "--crease"},
        {"depth_cue", "--depth-cue"}, {"ground", "--ground"}};
    const auto option = options.find(e.field());
    if (option == options.end()) throw e.source().empty() ? e.with_source(o.input) : e;
    throw InputError("command line", option->second, e.expected());
  }
  write_file_atomically(o.out, encode_png(img));
  logger().info("{}x{} at {} spp, {} triangles: {:.2f} s, {:.1f} Mrays/s; wrote {}", img.width, img.height,
                so.spp, stats.triangles, stats.seconds, double(stats.rays) / stats.seconds / 1e6, o.out);
}

}  // namespace

CommandSpec render_command() {
  return {
      "render", "the Embree still of a glTF, GLB or other mesh file", [](CLI::App& sub) {
        auto o = std::make_shared<RenderOptionsCli>();
        sub.footer(
            "Reads FILE back (what a user opens is what is rendered) and ray-traces it with Embree 3 from "
            "the "
            "file's first camera (or, with none or for formats without cameras, from +Z framing the model): "
            "base colours from the "
            "materials, "
            "a key, fill and rim light fixed to the camera (key and fill cast shadows), ambient occlusion, "
            "stratified anti-aliasing. Multi-threaded and deterministic: the same seed gives the same "
            "bytes.");
        sub.add_option("FILE", o->input, "a mesh file: .gltf, .glb, .obj, .ply, .off or .stl")
            ->required()
            ->type_name("FILE");
        sub.add_option("-o,--output", o->out, "the PNG to write")
            ->check(non_empty_path())
            ->required()
            ->type_name("FILE.png");
        sub.add_option("--width", o->width, "image width in pixels (default: from the camera's aspect ratio)")
            ->check(CLI::Range(1, 16384));
        sub.add_option("--height", o->height, "image height in pixels (default 960)")
            ->check(CLI::Range(1, 16384));
        sub.add_option("--spp", o->spp, "samples per pixel")
            ->check(CLI::Range(1, 4096))
            ->capture_default_str();
        sub.add_option("--seed", o->seed, "random seed")->capture_default_str();
        sub.add_option("--background", o->background, "background colour #rrggbb, or transparent")
            ->capture_default_str()
            ->type_name("COLOUR");
        sub.add_option("--eye", o->eye, "camera position X,Y,Z in the file's units (metres)")
            ->type_name("X,Y,Z");
        sub.add_option("--look-at", o->look_at, "point the camera looks at, X,Y,Z (metres)")
            ->type_name("X,Y,Z");
        sub.add_option("--fov", o->fov, "vertical field of view, degrees")->check(number_in(1.0, 179.0));
        sub.add_option("--outline", o->look.outline_px,
                       "ink outlines (silhouettes and creases) this many pixels wide; 0: none")
            ->check(number_in(0.0, kMaxOutlinePx))
            ->type_name("PX");
        sub.add_option("--crease", o->look.crease_deg, "normals further apart than this make a crease line")
            ->check(number_in(0.0, 180.0))
            ->capture_default_str()
            ->type_name("DEG");
        sub.add_option("--depth-cue", o->look.depth_cue,
                       "how far the farthest surface fades toward the background, in [0, 1]; 0: none")
            ->check(number_in(0.0, 1.0));
        sub.add_option(
               "--ground", o->look.ground,
               "darkness of the shadows on a ground below the model that shows only them, in [0, 1]; 0: "
               "no ground")
            ->check(number_in(0.0, 1.0));
        sub.add_option("--ao", o->ao, "ambient occlusion strength")
            ->check(number_in(0.0, 1.0))
            ->capture_default_str();
        return [o] { run_render(*o); };
      }};
}

}  // namespace serpentine::cli
