// SPDX-License-Identifier: GPL-3.0-or-later
// End-to-end runs of the serpentine program: outputs, exit codes, one-line errors, nothing
// half-written, and docs/cli.md in step with the command registry.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "brute_force_path.h"
#include "serpentine/curve/path.h"
#include "serpentine/exporters/gltf.h"
#include "serpentine/exporters/png.h"

namespace fs = std::filesystem;

namespace {

struct Result {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class Cli : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("serpentine_cli_" + std::to_string(::getpid()) + "_" +
                                        testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result run(const std::string& args) const {
    const fs::path err = dir_ / "stderr.txt";
    const std::string cmd = std::string(SERPENTINE_BIN) + " " + args + " 2>" + err.string();
    Result r;
    FILE* pipe = popen(cmd.c_str(), "r");
    char buf[4096];
    std::size_t n;
    while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
    const int status = pclose(pipe);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.err = slurp(err);
    return r;
  }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

// Inputs that are not regular files are refused before any reader opens them: a reader would wait
// on a FIFO or read a device forever. Each gives one line and exit 2, and writes nothing.
TEST_F(Cli, SpecialFilesAreRefusedBeforeTheyAreRead) {
  const fs::path fifo = dir_ / "scene.fifo", loop = dir_ / "loop.json", out = dir_ / "out";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  fs::create_symlink(loop, loop);  // a link to itself
  const std::string o = " -o " + out.string();
  const std::pair<std::string, std::string> cases[] = {
      {"run " + fifo.string() + o, "FIFO"},
      {"run /dev/zero" + o, "device"},
      {"run " + loop.string() + o, "loop of symbolic links"},
      {"run " + dir_.string() + o, "directory"},
      {"volume info /dev/urandom", "device"},
      {"skeleton " + fifo.string() + ".obj" + o, "does not exist"},
  };
  for (const auto& [args, what] : cases) {
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

// An empty output path would write into the working directory, and a --name with a directory part
// outside the output directory: both are refused.
TEST_F(Cli, OutputPathsStayWhereTheySay) {
  const std::string scene = std::string(SERPENTINE_SAMPLES_DIR) + "/fig3_7a_grid_3x3.json";
  Result r = run("run " + scene + " -o ''");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--output"), std::string::npos) << r.err;
  for (const char* name : {"../escape", "/tmp/abs", ".."}) {
    r = run("run " + scene + " -o " + (dir_ / "out").string() + " --name " + name);
    EXPECT_EQ(r.code, 2) << name << ": " << r.err;
    EXPECT_NE(r.err.find("--name"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  EXPECT_FALSE(fs::exists(dir_ / "escape.glb"));
}

TEST_F(Cli, PathJsonIsTheProvenOptimum) {
  const Result r = run("path --grid 3x4 --start 0,0 --end 2,3 --box 0,0,400,200 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j.at("optimal").get<bool>());
  std::vector<serpentine::Cell> nodes;
  for (const auto& n : j.at("nodes")) nodes.push_back({n[0].get<int>(), n[1].get<int>()});
  const serpentine::Grid g = serpentine::make_grid({0, 0, 400, 200}, 3, 4);
  EXPECT_EQ(serpentine::check_path(g, nodes, {0, 0}, {2, 3}), "");
  const double best = serpentine::test::brute_force_min_turn(g, {0, 0})[std::size_t(g.id({2, 3}))];
  EXPECT_NEAR(j.at("total_turn_deg").get<double>(), serpentine::rad_to_deg(best), 1e-9);
}

TEST_F(Cli, PathUnderATimeLimitGivesAPathAndAProvenBound) {
  // 7x7 between the top corners: the relaxation proves 1080 degrees, the optimum is 1170. With 10 ms
  // neither the relaxation (about 0.2 s) nor the exact search finishes: the beam's path, unproven,
  // with the bound 0 (docs/paths.md, "Limits").
  const auto started = std::chrono::steady_clock::now();
  const Result r = run("path --grid 7x7 --start 0,0 --end 0,6 --time-limit 0.01 --json");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), 5.0);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  std::vector<serpentine::Cell> nodes;
  for (const auto& n : j.at("nodes")) nodes.push_back({n[0].get<int>(), n[1].get<int>()});
  const serpentine::Grid g = serpentine::make_grid({0, 0, 700, 700}, 7, 7);
  EXPECT_EQ(serpentine::check_path(g, nodes, {0, 0}, {0, 6}), "");
  EXPECT_NEAR(j.at("total_turn_deg").get<double>(), serpentine::rad_to_deg(serpentine::total_turn(g, nodes)),
              1e-9);
  EXPECT_FALSE(j.at("optimal").get<bool>());
  EXPECT_EQ(j.at("lower_bound_deg").get<double>(), 0.0);
  EXPECT_GE(j.at("total_turn_deg").get<double>(), 1170 - 1e-9);
  EXPECT_EQ(j.at("method"), "beam+relaxation");
  EXPECT_EQ(run("path --grid 7x7 --start 0,0 --end 0,6 --time-limit -1").code, 2);
}

TEST_F(Cli, PathDrawingShowsTheOrder) {
  const Result r = run("path --grid 2x3 --start 0,0 --end 0,2 --exclude 1,2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("   0   3   4\n   1   2   x\n"), std::string::npos) << r.out;
}

TEST_F(Cli, InfeasiblePathExitsTwoWithOneLine) {
  const Result r = run("path --grid 3x3 --start 0,0 --end 2,2 --exclude 0,1 --exclude 1,1 --exclude 2,1");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            "serpentine: error: command line: --exclude: the excluded nodes cut the grid into 2 pieces; no "
            "path can "
            "visit them all\n");
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(run("path --grid 3x3 --start 0,0 --end 2,5").err,
            "serpentine: error: command line: --end: node 2,5 is outside the grid\n");
  EXPECT_EQ(run("path --grid 3 --start 0,0 --end 2,2").code, 2);
  EXPECT_EQ(run("path --grid 3x3 --end 2,2").code, 2);
}

TEST_F(Cli, CurveWritesItsThreeFiles) {
  const fs::path out = dir_ / "out";
  const Result r = run("-q curve " + std::string(SERPENTINE_SAMPLES_DIR) + "/fig6_1_four_sections.json -o " +
                       out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // -q
  const auto j = nlohmann::json::parse(slurp(out / "curve.json"));
  EXPECT_EQ(j.at("sections").size(), 4u);
  EXPECT_EQ(j.at("nurbs").at("degree"), 3);
  EXPECT_TRUE(j.at("path").at("optimal").get<bool>());
  EXPECT_EQ(j.at("nurbs").at("knots").size(), j.at("nurbs").at("control_points").size() + 4);
  for (const char* key : {"snaking", "sweep", "orientation"})
    EXPECT_TRUE(j.at("metrics").contains(key)) << key;
  const std::string svg = slurp(out / "path.svg");
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("id=\"cap_4\""), std::string::npos);
  const std::string obj = slurp(out / "curve.obj");
  EXPECT_NE(obj.find("o snaking_curve"), std::string::npos);
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << "temporary left behind: " << e.path();
  // Deterministic: a second run writes the same bytes.
  ASSERT_EQ(run("-q curve " + std::string(SERPENTINE_SAMPLES_DIR) + "/fig6_1_four_sections.json -o " +
                (dir_ / "again").string())
                .code,
            0);
  EXPECT_EQ(slurp(out / "curve.json"), slurp(dir_ / "again" / "curve.json"));
  EXPECT_EQ(slurp(out / "path.svg"), slurp(dir_ / "again" / "path.svg"));
}

TEST_F(Cli, BadSceneExitsTwoAndWritesNothing) {
  const fs::path scene =
      write("bad.json", R"({"curve": {"box": [0, 0, 400, 300], "grid": [3, 4], "start": [0, 0],
    "end": [1, 1], "exclude": [[0, 0]]}})");
  const fs::path out = dir_ / "never";
  const Result r = run("curve " + scene.string() + " -o " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "serpentine: error: " + scene.string() + ": curve.start: node 0,0 is excluded\n");
  EXPECT_FALSE(fs::exists(out));
  const Result missing = run("curve " + (dir_ / "nope.json").string() + " -o " + out.string());
  EXPECT_EQ(missing.code, 2);
  EXPECT_EQ(missing.err, "serpentine: error: " + (dir_ / "nope.json").string() + ": file: does not exist\n");
}

TEST_F(Cli, UnwritableOutputFailsWithoutLeavingTemporaries) {
  const fs::path blocker = write("blocker", "a file where a directory should go");
  const Result r = run("-q curve " + std::string(SERPENTINE_SAMPLES_DIR) + "/fig3_7a_grid_3x3.json -o " +
                       (blocker / "sub").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

// Every file under `dir` with its bytes: what must be unchanged after a failed or interrupted run.
std::map<std::string, std::string> listing(const fs::path& dir) {
  std::map<std::string, std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    out[fs::relative(e.path(), dir).string()] = e.is_directory() ? "<dir>" : slurp(e.path());
  return out;
}

// Starts the program with `args` (stdout and stderr to /dev/null, TMPDIR set), returns its pid.
pid_t start(const std::vector<std::string>& args, const fs::path& tmpdir) {
  const pid_t pid = fork();
  if (pid == 0) {
    setenv("TMPDIR", tmpdir.c_str(), 1);
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, 1), dup2(null, 2);
    std::vector<char*> argv{const_cast<char*>(SERPENTINE_BIN)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(SERPENTINE_BIN, argv.data());
    _exit(127);
  }
  return pid;
}

int exit_code(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

bool temporaries_in(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos ||
        e.path().filename().string().find(".old-") != std::string::npos)
      return true;
  return false;
}

// SIGINT and SIGTERM halfway through the image sweep sample (about half a minute of work): exit
// 130 and 143, nothing in -o, no temporary beside it, no scratch left under TMPDIR.
TEST_F(Cli, AnInterruptHalfwayLeavesNothingBehind) {
  const fs::path out = dir_ / "out", scratch = dir_ / "scratch";
  fs::create_directories(scratch);
  for (const int sig : {SIGINT, SIGTERM}) {
    const pid_t pid = start(
        {"-q", "run", std::string(SERPENTINE_SAMPLES_DIR) + "/coax_image_sweep.json", "-o", out.string()},
        scratch);
    std::this_thread::sleep_for(std::chrono::seconds(4));
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, WNOHANG), 0) << "the run ended before it could be interrupted";
    kill(pid, sig);
    EXPECT_EQ(exit_code(pid), 128 + sig);
    EXPECT_FALSE(fs::exists(out));
    EXPECT_TRUE(fs::is_empty(scratch));
    EXPECT_FALSE(temporaries_in(dir_));
  }
}

// Interrupts at any moment of a short run, the final renames included: the directory holds either
// the earlier set or the whole new one, never a mixture or a temporary.
TEST_F(Cli, AnInterruptAtAnyMomentLeavesOneWholeSet) {
  const fs::path out = dir_ / "out", scratch = dir_ / "scratch";
  fs::create_directories(scratch);
  const std::string small = std::string(SERPENTINE_SAMPLES_DIR) + "/fig3_7a_grid_3x3.json";
  const std::string other = std::string(SERPENTINE_SAMPLES_DIR) + "/fig3_7b_grid_3x5.json";
  ASSERT_EQ(exit_code(start({"-q", "curve", small, "-o", out.string()}, scratch)), 0);
  const auto first = listing(out);
  const auto begun = std::chrono::steady_clock::now();
  ASSERT_EQ(exit_code(start({"-q", "curve", other, "-o", out.string()}, scratch)), 0);
  // The interrupts spread over 1.3 times a whole run's time (the sanitized build is slower).
  const double run_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begun).count();
  const auto second = listing(out);
  ASSERT_FALSE(first == second);
  int interrupted = 0, finished = 0;
  for (int i = 0; i < 24; ++i) {
    const bool to_first = i % 2 == 0;
    const auto before = listing(out);
    const pid_t pid = start({"-q", "curve", to_first ? small : other, "-o", out.string()}, scratch);
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(5 + 1.3 * run_ms * i / 23));
    kill(pid, SIGINT);
    const int code = exit_code(pid);
    if (code == 130 || code == -SIGINT) {  // the latter: before main() installed its handler
      ++interrupted;
      EXPECT_TRUE(listing(out) == before) << "attempt " << i << ": interrupted, the directory changed";
    } else {
      ++finished;
      EXPECT_EQ(code, 0);
      EXPECT_TRUE(listing(out) == (to_first ? first : second))
          << "attempt " << i << ": not the whole new set";
    }
    EXPECT_FALSE(temporaries_in(dir_)) << "attempt " << i;
  }
  EXPECT_GT(interrupted, 0);
  EXPECT_GT(finished, 0);
}

// A full disk, as a file-size limit (ulimit -f 100: 100 KiB a file): the demo's larger files cannot
// be written; one line, a non-zero exit, and the earlier demo in the directory byte for byte.
TEST_F(Cli, AFullDiskLeavesTheTargetUnchanged) {
  const fs::path out = dir_ / "demo";
  ASSERT_EQ(run("-q demo -o " + out.string()).code, 0);
  for (const auto& e : fs::directory_iterator(out))  // earlier files unlike the new ones
    std::ofstream(e.path()) << "earlier " << e.path().filename().string();
  const auto before = listing(out);
  const std::string cmd = "bash -c 'ulimit -f 100; exec " + std::string(SERPENTINE_BIN) + " -q demo -o " +
                          out.string() + "' 2>" + (dir_ / "err.txt").string();
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << status;
  const std::string err = slurp(dir_ / "err.txt");
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("disk full or file too large"), std::string::npos) << err;
  EXPECT_TRUE(listing(out) == before) << "the earlier demo was changed";
  EXPECT_FALSE(temporaries_in(dir_));
}

TEST_F(Cli, DemoWritesTheWholeIllustrationDeterministically) {
  const fs::path out = dir_ / "demo";
  const Result r = run("-q demo -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f :
       {"demo.gltf", "demo.bin", "demo.glb", "demo.obj", "demo.mtl", "demo.png", "path.svg", "report.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const serpentine::RgbaImage png = serpentine::decode_png(slurp(out / "demo.png"), "demo.png");
  EXPECT_EQ(png.width, 1280);
  EXPECT_EQ(png.height, 960);
  const auto report = nlohmann::json::parse(slurp(out / "report.json"));
  const serpentine::Assembly glb = serpentine::read_gltf(out / "demo.glb");
  EXPECT_EQ(report["counts"]["parts"], glb.parts.size());
  EXPECT_EQ(report["counts"]["triangles"], glb.triangle_count());
  EXPECT_EQ(glb.parts.size(), 10u);  // 4 + 3 + 2 + 1 layers
  for (const auto& part : report["tube"]["parts"])
    EXPECT_TRUE(part["watertight"].get<bool>()) << part["name"];
  EXPECT_TRUE(report["tube"]["clearance"]["clear"].get<bool>());
  EXPECT_EQ(report["curve"]["metrics"]["orientation"]["caps_facing_camera"], 4);
  for (const char* key : {"curve_s", "tube_s", "export_s", "render_s", "total_s"})
    EXPECT_TRUE(report["timings"].contains(key)) << key;
  ASSERT_EQ(run("-q demo -o " + (dir_ / "again").string()).code, 0);
  EXPECT_EQ(slurp(out / "demo.glb"), slurp(dir_ / "again" / "demo.glb"));
  EXPECT_EQ(slurp(out / "demo.png"), slurp(dir_ / "again" / "demo.png"));
}

// The bounding box of what a still shows (pixels not the white background): {x0, y0, x1, y1}.
std::array<int, 4> shown_box(const serpentine::RgbaImage& img) {
  std::array<int, 4> b{img.width, img.height, -1, -1};
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* p = img.at(x, y);
      if (p[0] > 245 && p[1] > 245 && p[2] > 245) continue;
      b[0] = std::min(b[0], x), b[1] = std::min(b[1], y), b[2] = std::max(b[2], x), b[3] = std::max(b[3], y);
    }
  return b;
}

// output.still.frame "fit" (the default) narrows the field of view around what was built, from the
// scene's eye and direction: the picture fills the frame to its margin where the scene's camera left
// most of it empty, and the glTF's camera is the still's. --width and --spp make a quick preview.
TEST_F(Cli, StillsAreFramedOnWhatWasBuilt) {
  const std::string demo = std::string(SERPENTINE_SAMPLES_DIR) + "/demo_coax.json";
  auto scene = nlohmann::json::parse(slurp(demo));
  scene["output"]["still"] = {{"frame", "scene"}};
  const fs::path as_scene = write("as_scene.json", scene.dump());
  ASSERT_EQ(run("-q run " + demo + " -o " + (dir_ / "fit").string() + " --width 320 --spp 2").code, 0);
  ASSERT_EQ(
      run("-q run " + as_scene.string() + " -o " + (dir_ / "scene").string() + " --width 320 --spp 2").code,
      0);
  const auto fit = serpentine::decode_png(slurp(dir_ / "fit" / "demo_coax.png"), "fit.png");
  const auto kept = serpentine::decode_png(slurp(dir_ / "scene" / "as_scene.png"), "scene.png");
  ASSERT_EQ(fit.width, 320);
  ASSERT_EQ(fit.height, 240);  // the scene's aspect
  const auto bf = shown_box(fit), bs = shown_box(kept);
  const double fill_fit = std::max(double(bf[2] - bf[0]) / fit.width, double(bf[3] - bf[1]) / fit.height);
  const double fill_scene = std::max(double(bs[2] - bs[0]) / kept.width, double(bs[3] - bs[1]) / kept.height);
  EXPECT_GT(fill_fit, 0.85) << "fit: the picture fills the frame to its margin";
  EXPECT_LT(fill_fit, 0.97) << "fit: and keeps a margin";
  EXPECT_LT(fill_scene, 0.8 * fill_fit) << "the scene's camera leaves more of the frame empty";
  // The glTF's camera: the scene's eye and direction, the fitted field of view.
  const serpentine::Assembly a = serpentine::read_gltf(dir_ / "fit" / "demo_coax.glb");
  EXPECT_LT((a.camera.position - serpentine::Vec3(0, 0, 0.8)).norm(), 1e-9);  // (0, 0, 800) mm
  EXPECT_NEAR(a.camera.forward().dot(-serpentine::Vec3::UnitZ()), 1, 1e-9);
  EXPECT_LT(a.camera.fov_deg, 0.8 * scene["camera"]["fov_deg"].get<double>());
  // --no-still writes no still.
  ASSERT_EQ(run("-q run " + demo + " -o " + (dir_ / "none").string() + " --no-still").code, 0);
  EXPECT_FALSE(fs::exists(dir_ / "none" / "demo_coax.png"));
  EXPECT_TRUE(fs::exists(dir_ / "none" / "demo_coax.glb"));
}

// The scene's looks reach the still, the outline's width scaled with the still's: the share of
// the picture that is ink (each pixel's darkening against the same still without outlines, as a
// share of the way to the ink's level) stays as the width doubles. A look out of range, from the
// scene or the command line, is one line and exit code 2.
TEST_F(Cli, TheScenesLooksReachTheStill) {
  const std::string demo = std::string(SERPENTINE_SAMPLES_DIR) + "/demo_coax.json";
  auto scene = nlohmann::json::parse(slurp(demo));
  const fs::path plain = write("plain.json", scene.dump());
  scene["output"]["still"] = {{"outline", true}};
  const fs::path inked = write("inked.json", scene.dump());
  auto still = [&](const fs::path& scene_file, int width) {
    const std::string out = (dir_ / (scene_file.stem().string() + std::to_string(width))).string();
    const Result r =
        run("-q run " + scene_file.string() + " -o " + out + " --spp 2 --width " + std::to_string(width));
    EXPECT_EQ(r.code, 0) << r.err;
    return serpentine::decode_png(slurp(fs::path(out) / (scene_file.stem().string() + ".png")), "still");
  };
  auto ink_share = [&](int width) {
    const auto with = still(inked, width), without = still(plain, width);
    double ink = 0;
    for (int y = 0; y < with.height; ++y)
      for (int x = 0; x < with.width; ++x) {
        const double p = without.at(x, y)[1], q = with.at(x, y)[1];
        if (p > 60) ink += std::clamp((p - q) / (p - 26), 0.0, 1.0);  // the ink is level 26
      }
    return ink / (double(with.width) * with.height);
  };
  const double small = ink_share(320), large = ink_share(640);
  EXPECT_GT(small, 0.002) << "the outline adds ink";
  EXPECT_NEAR(large / small, 1.0, 0.25) << "ink share " << small << " at 320, " << large << " at 640";
  scene["output"]["still"] = {{"ground", 1.5}};
  const fs::path bad = write("bad_look.json", scene.dump());
  const Result b = run("run " + bad.string() + " -o " + (dir_ / "bad").string());
  EXPECT_EQ(b.code, 2);
  EXPECT_EQ(b.err, "serpentine: error: " + bad.string() +
                       ": output.still.ground: a number in [0, 1] expected, got 1.5\n");
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
  const Result n = run("render " + (dir_ / "inked320" / "inked.glb").string() + " -o " +
                       (dir_ / "n.png").string() + " --outline nan");
  EXPECT_EQ(n.code, 2);
  EXPECT_NE(n.err.find("--outline"), std::string::npos) << n.err;
  EXPECT_FALSE(fs::exists(dir_ / "n.png"));
}

// Numbers on the command line are finite and in range: CLI11's own range check lets NaN through
// (issue: `path --time-limit nan` was accepted). One line, exit code 2, the option named.
TEST_F(Cli, CommandLineNumbersMustBeFinite) {
  const Result p = run("path --grid 3x3 --start 0,0 --end 2,2 --time-limit nan");
  EXPECT_EQ(p.code, 2);
  EXPECT_EQ(p.err,
            "serpentine: error: command line: --time-limit: a number in [0, 1000000] expected, got 'nan'\n");
  const Result s = run("skeleton x.off -o " + (dir_ / "k").string() + " --time-limit inf");
  EXPECT_EQ(s.code, 2);
  EXPECT_NE(s.err.find("--time-limit: a number in [0, 1000000] expected, got 'inf'"), std::string::npos)
      << s.err;
  for (const char* option : {"--fov", "--outline", "--crease", "--depth-cue", "--ground", "--ao"}) {
    const Result r = run("render m.glb -o " + (dir_ / "m.png").string() + " " + option + " nan");
    EXPECT_EQ(r.code, 2) << option;
    EXPECT_NE(r.err.find(std::string(option) + ": a number in ["), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "k"));
  EXPECT_FALSE(fs::exists(dir_ / "m.png"));
}

TEST_F(Cli, RunNamesFilesAfterTheScene) {
  const fs::path scene = write(
      "tiny.json",
      R"({"curve": {"box": [100, 100, 300, 250], "grid": [2, 2], "start": [100, 100], "end": [100, 250]},
    "image": {"width": 400, "height": 300}, "sections": [{"radius": 4}], "output": {"obj": false, "still": {"spp": 1}}})");
  const Result r = run("-q run " + scene.string() + " -o " + (dir_ / "o").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "o" / "tiny.glb"));
  EXPECT_TRUE(fs::exists(dir_ / "o" / "tiny.png"));
  EXPECT_FALSE(fs::exists(dir_ / "o" / "tiny.obj"));
  EXPECT_EQ(serpentine::decode_png(slurp(dir_ / "o" / "tiny.png"), "tiny.png").width, 400);
}

TEST_F(Cli, TubesThatWouldFoldStopWithNothingWritten) {
  const fs::path scene =
      write("fat.json", R"({"curve": {"box": [200, 200, 1000, 700], "grid": [3, 4], "start": [200, 200],
    "end": [1000, 700], "depth": {"spacing": "uniform", "change": 20, "offset": 500}}, "sections": [{"radius": 60}]})");
  const Result r = run("-q run " + scene.string() + " -o " + (dir_ / "never").string());
  EXPECT_EQ(r.code, 2);
  // One error line (after the warning that the caps cannot turn toward the eye in so little depth).
  const std::string error = r.err.substr(r.err.find("serpentine: error:"));
  EXPECT_EQ(std::count(error.begin(), error.end(), '\n'), 1) << r.err;
  EXPECT_NE(error.find(scene.string() + ": sections: "), std::string::npos) << r.err;
  EXPECT_NE(error.find("on_overlap"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "never"));
}

TEST_F(Cli, TubeWritesTheChosenFormat) {
  const std::string sample = std::string(SERPENTINE_SAMPLES_DIR) + "/fig6_10_excluded_node.json";
  ASSERT_EQ(run("-q tube " + sample + " -o " + (dir_ / "t.obj").string()).code, 0);
  EXPECT_TRUE(fs::exists(dir_ / "t.mtl"));
  ASSERT_EQ(run("-q tube " + sample + " -o " + (dir_ / "t.gltf").string()).code, 0);
  EXPECT_TRUE(fs::exists(dir_ / "t.bin"));
  EXPECT_EQ(serpentine::read_gltf(dir_ / "t.gltf").parts.size(), 1u);
  const Result bad = run("tube " + sample + " -o " + (dir_ / "t.stl").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--output: a file ending in .obj, .glb or .gltf expected"), std::string::npos)
      << bad.err;
}

TEST_F(Cli, RenderReadsGltfAndChecksItsOptions) {
  ASSERT_EQ(run("-q tube " + std::string(SERPENTINE_SAMPLES_DIR) + "/fig6_10_excluded_node.json -o " +
                (dir_ / "m.glb").string())
                .code,
            0);
  const Result r = run("-q render " + (dir_ / "m.glb").string() + " -o " + (dir_ / "m.png").string() +
                       " --width 160 --spp 2");
  ASSERT_EQ(r.code, 0) << r.err;
  const serpentine::RgbaImage img = serpentine::decode_png(slurp(dir_ / "m.png"), "m.png");
  EXPECT_EQ(img.width, 160);
  EXPECT_EQ(img.height, 120);  // the camera's 4:3 aspect
  const Result transparent = run("-q render " + (dir_ / "m.glb").string() + " -o " +
                                 (dir_ / "t.png").string() + " --width 64 --spp 1 --background transparent");
  ASSERT_EQ(transparent.code, 0);
  EXPECT_EQ(serpentine::decode_png(slurp(dir_ / "t.png"), "t.png").at(0, 0)[3], 0);
  EXPECT_EQ(
      run("render " + (dir_ / "m.glb").string() + " -o " + (dir_ / "x.png").string() + " --background pink")
          .code,
      2);
  EXPECT_EQ(run("render " + (dir_ / "m.glb").string() + " -o " + (dir_ / "x.jpg").string()).code, 2);
  EXPECT_EQ(run("render " + (dir_ / "m.glb").string() + " -o " + (dir_ / "x.png").string() + " --spp 0").code,
            2);
  const fs::path junk = write("junk.glb", "this is not a glTF file");
  const Result j = run("render " + junk.string() + " -o " + (dir_ / "x.png").string());
  EXPECT_EQ(j.code, 2);
  EXPECT_EQ(j.err.rfind("serpentine: error: " + junk.string() + ": glTF: ", 0), 0u) << j.err;
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
}

TEST_F(Cli, HelpAndVersion) {
  const Result v = run("--version");
  EXPECT_EQ(v.code, 0);
  for (const char* lib : {"OpenVDB", "CGAL", "OpenMesh", "Embree", "tinygltf"})
    EXPECT_NE(v.out.find(lib), std::string::npos) << lib;
  for (const char* cmd : {"path", "curve", "tube", "render", "run", "demo"}) {
    const Result h = run(std::string(cmd) + " --help");
    EXPECT_EQ(h.code, 0);
    EXPECT_NE(h.out.find("Usage: serpentine " + std::string(cmd)), std::string::npos);
  }
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
}

TEST_F(Cli, DocsCliMdMatchesTheRegistry) {
  const Result r = run("help-markdown");
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(r.out, slurp(fs::path(SERPENTINE_SOURCE_DIR) / "docs" / "cli.md"))
      << "docs/cli.md is stale: regenerate it with `serpentine help-markdown > docs/cli.md`";
}

}  // namespace

// ---- the volume stage ----

TEST_F(Cli, SampleThenVolumeInfoJson) {
  ASSERT_EQ(run("sample sphere -o " + dir_.string()).code, 0);
  for (const char* f : {"sphere_labels.nrrd", "sphere_labels.txt"}) EXPECT_TRUE(fs::exists(dir_ / f)) << f;
  const Result r = run("volume info --json " + (dir_ / "sphere_labels.nrrd").string() + " --label-table " +
                       (dir_ / "sphere_labels.txt").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  std::set<std::string> keys;
  for (const auto& item : j.items()) keys.insert(item.key());
  EXPECT_EQ(keys,
            (std::set<std::string>{"dims", "spacing", "origin", "direction", "type", "range", "labels"}));
  EXPECT_EQ(j["dims"], nlohmann::json({64, 51, 32}));
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(j["spacing"][a].get<double>(), (std::array<double, 3>{0.8, 1.0, 1.6}[a]), 1e-12);
  EXPECT_EQ(j["type"], "uint8");
  EXPECT_EQ(j["direction"].size(), 3u);
  ASSERT_EQ(j["labels"].size(), 2u);
  EXPECT_EQ(j["labels"][1]["id"], 1);
  EXPECT_EQ(j["labels"][1]["name"], "ball");
  // The ball's voxels make about 4/3 pi 20^3 mm3.
  EXPECT_NEAR(j["labels"][1]["volume_mm3"].get<double>() / (4.0 / 3 * 3.14159265 * 8000), 1.0, 0.02);
}

TEST_F(Cli, VolumeMeshWritesVdbObjAndGlb) {
  ASSERT_EQ(run("sample vessel -o " + dir_.string() + " --size 32").code, 0);
  const std::string base = "volume mesh " + (dir_ / "vessel.nrrd").string() + " --label-file " +
                           (dir_ / "vessel_labels.nrrd").string() + " --label-table " +
                           (dir_ / "vessel_labels.txt").string() + " --labels vessel";
  for (const char* out : {"v.vdb", "v.obj", "v.glb"}) {
    const Result r = run(base + " -o " + (dir_ / out).string());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_GT(fs::file_size(dir_ / out), 1000u) << out;
  }
  const serpentine::Assembly a = serpentine::read_gltf(dir_ / "v.glb");
  ASSERT_EQ(a.parts.size(), 1u);
  EXPECT_EQ(a.parts[0].material.name, "vessel");
  EXPECT_TRUE(serpentine::inspect_topology(a.parts[0].mesh, 1e-7).watertight());
  // An intensity iso-surface and a pyramid level.
  EXPECT_EQ(run("volume mesh " + (dir_ / "vessel.nrrd").string() + " --iso 200 --level 1 -o " +
                (dir_ / "iso.obj").string())
                .code,
            0);
}

TEST_F(Cli, VolumeErrorsAreOneLineWithNothingWritten) {
  ASSERT_EQ(run("sample coax -o " + dir_.string() + " --size 32").code, 0);
  const std::string coax = (dir_ / "coax_labels.nrrd").string();
  struct Case {
    std::string args, needle;
  };
  const Case cases[] = {
      {"volume mesh " + coax + " --labels 9 -o " + (dir_ / "a.obj").string(), "no voxel selected"},
      {"volume mesh " + coax + " --labels 1 -o " + (dir_ / "a.stl").string(), "--output"},
      {"volume mesh " + coax + " -o " + (dir_ / "a.obj").string(), "--labels"},
      {"volume mesh " + coax + " --labels marrow -o " + (dir_ / "a.obj").string(), "--labels[0]"},
      {"volume mesh " + coax + " --labels 1 --box 1,2,3 -o " + (dir_ / "a.obj").string(), "--box"},
      {"volume mesh " + coax + " --labels 1 --label-file " + (dir_ / "coax_labels.txt").string() + " -o " +
           (dir_ / "a.obj").string(),
       "coax_labels.txt"},
      {"volume info " + (dir_ / "missing.nii.gz").string(), "does not exist"},
      {"sample torus -o " + dir_.string(), "NAME"},
  };
  for (const Case& c : cases) {
    const Result r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "a.obj"));
  }
}

TEST_F(Cli, RunWithStructureAndContext) {
  const Result r =
      run(std::string("-q run ") + SERPENTINE_SAMPLES_DIR + "/vessel_in_tissue.json -o " + dir_.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto report = nlohmann::json::parse(slurp(dir_ / "report.json"));
  for (const char* block : {"structure", "context"}) {
    EXPECT_TRUE(report["volume"][block]["watertight"].get<bool>()) << block;
    EXPECT_GT(report["volume"][block]["triangles"].get<int>(), 1000) << block;
  }
  EXPECT_EQ(report["volume"]["structure"]["labels"], nlohmann::json({2}));
  EXPECT_EQ(report["volume"]["context"]["level"], 1);
  EXPECT_TRUE(fs::exists(dir_ / "vessel_in_tissue.vdb"));
  const serpentine::Assembly a = serpentine::read_gltf(dir_ / "vessel_in_tissue.glb");
  bool translucent_context = false;
  for (const auto& p : a.parts)
    if (p.name == "context") translucent_context = p.material.base_color.a < 1;
  EXPECT_TRUE(translucent_context);
}

// A saved sculpt reloads: the layered cube's three strokes, saved, then replayed from sculpt.vdb
// alone, remove the same voxels; the first stroke saved and the other two on top remove nearly the
// same (the sum of footprints is the same up to float rounding at the threshold).
TEST_F(Cli, SavedSculptReloadsAndStrokesContinueFromIt) {
  const fs::path sample = fs::path(SERPENTINE_SAMPLES_DIR) / "layered_cube_sculpt.json";
  auto scene = nlohmann::json::parse(slurp(sample));
  scene.erase("context");  // no stills: the sculpt alone
  for (const char* key : {"volume", "label_table"})
    scene["structure"][key] =
        (fs::path(SERPENTINE_SAMPLES_DIR) / scene["structure"][key].get<std::string>()).string();
  auto removed_voxels = [&](const nlohmann::json& s, const std::string& name) {
    const fs::path file = dir_ / (name + ".json"), out = dir_ / name;
    std::ofstream(file) << s.dump();
    const Result r = run("-q sculpt " + file.string() + " -o " + out.string() + " --spp 1");
    EXPECT_EQ(r.code, 0) << r.err;
    const Result info = run("volume info --json " + (out / "removed.nrrd").string());
    EXPECT_EQ(info.code, 0) << info.err;
    return nlohmann::json::parse(info.out)["labels"][1]["voxels"].get<int>();
  };
  const int all = removed_voxels(scene, "all");
  EXPECT_GT(all, 10000);
  auto replay = scene;
  replay["sculpt"]["grid"] = (dir_ / "all" / "sculpt.vdb").string();
  replay["sculpt"]["strokes"] = nlohmann::json::array();
  EXPECT_EQ(removed_voxels(replay, "replay"), all);
  auto first = scene;
  first["sculpt"]["strokes"] = nlohmann::json::array({scene["sculpt"]["strokes"][0]});
  const int first_only = removed_voxels(first, "first");
  EXPECT_LT(first_only, all - 1000);
  auto rest = scene;
  rest["sculpt"]["grid"] = (dir_ / "first" / "sculpt.vdb").string();
  rest["sculpt"]["strokes"].erase(0);
  EXPECT_NEAR(removed_voxels(rest, "rest"), all, all * 0.001);
}

// The skeleton stage on the bent vessel: both skeletons agree, the structure is branchless, the
// smoothed curve runs end to end through the vessel, every file is there; bad input is one line.
TEST_F(Cli, SkeletonOfTheVesselSample) {
  const std::string labels = std::string(SERPENTINE_SAMPLES_DIR) + "/volumes/vessel_labels.nrrd";
  const Result r = run("-q skeleton " + labels + " --labels 2 --spp 1 -o " + dir_.string());
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"skeleton_mcf.obj", "skeleton_thinning.obj", "skeleton.obj", "skeleton.glb",
                        "skeleton.png", "report.json"})
    EXPECT_TRUE(fs::exists(dir_ / f)) << f;
  const auto report = nlohmann::json::parse(slurp(dir_ / "report.json"));
  // The choice is a measurement: the one used is the more medial (the thinning within a tenth of
  // a voxel), and the report says so. On this vessel the flow is (0.10 voxels off against 0.38).
  const auto& medial = report["medialness"];
  const std::string used = report["used"], other = used == "mcf" ? "thinning" : "mcf";
  EXPECT_LE(medial[used]["off_centre_mean_voxels"].get<double>(),
            medial[other]["off_centre_mean_voxels"].get<double>() + 0.1);
  EXPECT_FALSE(report["reason"].get<std::string>().empty());
  ASSERT_EQ(report["ends"].size(), 2u);
  for (const auto& e : report["ends"])
    EXPECT_EQ(e["kind"], "rounded") << "the vessel's ends are capsule caps";
  EXPECT_EQ(report["branches"], 0);
  EXPECT_EQ(report["branch_nodes"], 0);
  EXPECT_EQ(report["loops"], 0);
  EXPECT_LT(report["agreement"]["hausdorff_voxels"].get<double>(), 2.5);
  EXPECT_LT(report["agreement"]["mean_voxels"].get<double>(), 1.0);
  EXPECT_TRUE(report["mcf"]["converged"].get<bool>());
  // The vessel runs from near z = 0 to near the top of its 47 mm block: so does the curve.
  const double z0 = report["curve"]["start"][2], z1 = report["curve"]["end"][2];
  EXPECT_GT(std::abs(z1 - z0), 30.0);
  // OBJ lines: "l" records, and as many "v" as the graph has nodes.
  const std::string obj = slurp(dir_ / "skeleton.obj");
  EXPECT_NE(obj.find("\nl 1 2\n"), std::string::npos);

  const Result mesh_labels = run("-q skeleton " + labels + ".obj --labels 2 -o " + (dir_ / "x").string());
  EXPECT_EQ(mesh_labels.code, 2);
  const Result no_labels = run("-q skeleton " + labels + " -o " + (dir_ / "y").string());
  EXPECT_EQ(no_labels.code, 2);
  EXPECT_NE(no_labels.err.find("--labels"), std::string::npos) << no_labels.err;
  EXPECT_FALSE(fs::exists(dir_ / "y"));
  std::ofstream(dir_ / "broken.off") << "OFF\n3 1 0\n0 0 0\n1 0 0\n";
  const Result broken = run("-q skeleton " + (dir_ / "broken.off").string() + " -o " + (dir_ / "z").string());
  EXPECT_EQ(broken.code, 2);
  EXPECT_NE(broken.err.find("broken.off"), std::string::npos) << broken.err;
  EXPECT_EQ(std::count(broken.err.begin(), broken.err.end(), '\n'), 1) << broken.err;
  // Chosen ends: both or neither, three finite numbers each.
  const Result half = run("-q skeleton " + labels + " --labels 2 --from 1,2,3 -o " + (dir_ / "w").string());
  EXPECT_EQ(half.code, 2);
  EXPECT_NE(half.err.find("--to"), std::string::npos) << half.err;
  const Result nan =
      run("-q skeleton " + labels + " --labels 2 --from 1,2,nan --to 1,2,3 -o " + (dir_ / "w").string());
  EXPECT_EQ(nan.code, 2);
  EXPECT_NE(nan.err.find("--from"), std::string::npos) << nan.err;
  EXPECT_FALSE(fs::exists(dir_ / "w"));
}

// The bent-vessel deformation sample, its file paths made absolute (to be written elsewhere).
nlohmann::json vessel_sections_scene() {
  auto scene =
      nlohmann::json::parse(slurp(std::string(SERPENTINE_SAMPLES_DIR) + "/bent_vessel_sections.json"));
  for (const char* key : {"volume", "label_file", "label_table"})
    scene["structure"][key] =
        std::string(SERPENTINE_SAMPLES_DIR) + "/" + scene["structure"][key].get<std::string>();
  return scene;
}

// The deform stage on the bent vessel: two structure sections from two pyramid levels, attached
// where the skeleton starts; the grid and vertex results agree within a voxel; no fold.
TEST_F(Cli, DeformLaysTheVesselAlongTheCurve) {
  const std::string sample = std::string(SERPENTINE_SAMPLES_DIR) + "/bent_vessel_sections.json";
  const Result r = run("-q deform " + sample + " --name vessel -o " + dir_.string());
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f :
       {"vessel.gltf", "vessel.bin", "vessel.glb", "vessel.obj", "vessel.mtl", "vessel.vdb", "vessel.png",
        "deformed_grid.obj", "deformed_vertices.obj", "path.svg", "report.json"})
    EXPECT_TRUE(fs::exists(dir_ / f)) << f;
  const auto report = nlohmann::json::parse(slurp(dir_ / "report.json"));
  const auto& d = report["deformation"];
  EXPECT_LT(d["grid_vs_vertex_hausdorff_voxels"].get<double>(), 1.0);
  EXPECT_LT(d["grid_vs_vertex_mean_voxels"].get<double>(), 0.2);
  EXPECT_TRUE(d["fold_over"].empty()) << d["fold_over"].dump();
  EXPECT_TRUE(d["attached"].get<bool>());
  for (int a = 0; a < 3; ++a)  // the curve starts where the skeleton does
    EXPECT_NEAR(d["target"]["start"][a].get<double>(), d["skeleton"]["start"][a].get<double>(), 1e-6);
  // Cross-section kept: the volume grows with the stretch.
  EXPECT_NEAR(d["volume_ratio"].get<double>() / d["stretch"].get<double>(), 1, 0.03);
  ASSERT_EQ(d["sections"].size(), 2u);
  EXPECT_EQ(d["sections"][0]["level"], 1);  // coarser farther from the viewer
  EXPECT_EQ(d["sections"][1]["level"], 0);
  for (const auto& s : d["sections"]) EXPECT_TRUE(s["watertight"].get<bool>()) << s.dump();
  EXPECT_NEAR(d["sections"][0]["s1"].get<double>(), d["sections"][1]["s0"].get<double>(), 1e-9);
  // No tubes in the deform stage alone; the parts are the two sections.
  std::vector<std::string> names;
  for (const auto& p : report["tube"]["parts"]) names.push_back(p["name"]);
  EXPECT_TRUE(names.empty());
  EXPECT_EQ(report["counts"]["parts"], 2);
}

// The whole scene: the tube section after the structure sections keeps its scene index.
TEST_F(Cli, RunAddsTheTubeSectionAndTheContext) {
  auto scene = vessel_sections_scene();
  scene["output"] = {{"still", false}, {"gltf", false}, {"obj", false}};
  const fs::path file = write("scene.json", scene.dump());
  const Result r = run("-q run " + file.string() + " -o " + dir_.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto report = nlohmann::json::parse(slurp(dir_ / "report.json"));
  ASSERT_EQ(report["tube"]["parts"].size(), 1u);
  EXPECT_EQ(report["tube"]["parts"][0]["name"], "section_3/tube");
  EXPECT_TRUE(report["volume"].contains("context"));
  EXPECT_FALSE(report["volume"].contains("structure"));  // deformed instead of left in place
  EXPECT_EQ(report["counts"]["parts"], 4);
}

// A curve too tight for the vessel: fold-over is reported with where and what to change.
TEST_F(Cli, DeformReportsFoldOver) {
  auto scene = vessel_sections_scene();
  scene["curve"]["box"] = {900, 400, 960, 460};  // a few millimetres across at this depth
  scene["curve"]["start"] = {900, 400};
  scene["curve"]["end"] = {960, 460};
  scene["curve"]["depth"] = {{"spacing", "uniform"}, {"change", 2}, {"offset", 150}};
  scene["deform"] = {{"attach", false}};  // else the first leg runs from the vessel to the box
  scene["output"] = {{"still", false}, {"gltf", false}, {"obj", false}, {"glb", false}};
  const Result r = run("deform " + write("fold.json", scene.dump()).string() + " -o " + dir_.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("folds over"), std::string::npos) << r.err;
  const auto folds = nlohmann::json::parse(slurp(dir_ / "report.json"))["deformation"]["fold_over"];
  ASSERT_FALSE(folds.empty());
  for (const auto& f : folds) {
    EXPECT_GT(f["ratio"].get<double>(), 1.0);
    EXPECT_FALSE(f["remedy"].get<std::string>().empty());
  }
}

// An existing mesh with UVs on a straight axis: the UVs survive, the two methods agree.
TEST_F(Cli, DeformAnExistingMeshKeepsItsUvs) {
  const std::string sample = std::string(SERPENTINE_SAMPLES_DIR) + "/mesh_stem_deform.json";
  const Result r = run("-q deform " + sample + " --name stem -o " + dir_.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto d = nlohmann::json::parse(slurp(dir_ / "report.json"))["deformation"];
  EXPECT_EQ(d["skeleton"]["used"], "axis");
  EXPECT_LT(d["grid_vs_vertex_hausdorff_voxels"].get<double>(), 1.0);
  const std::string obj = slurp(dir_ / "deformed_vertices.obj");
  EXPECT_NE(obj.find("\nvt "), std::string::npos);
  EXPECT_NE(slurp(dir_ / "stem.gltf").find("TEXCOORD_0"), std::string::npos);
}

// Meshes other tools made (assimp-testmodels): a 12-triangle textured 1 m box bends along the curve
// (its edges split along the skeleton), too thick for the bend it is shrunk until CGAL finds no
// self-intersection, and keeps its texture; the spider's leg is lifted out by its group name and
// the rest of the spider stays as context with its materials and textures beside the OBJ.
TEST_F(Cli, MeshesFromOtherToolsKeepTheirMaterialsAndDoNotFold) {
  const std::string samples = SERPENTINE_SAMPLES_DIR;
  Result r = run("-q run " + samples + "/mesh_box_textured.json -o " + (dir_ / "box").string());
  ASSERT_EQ(r.code, 0) << r.err;
  auto m = nlohmann::json::parse(slurp(dir_ / "box" / "report.json"))["deformation"]["sections"][0];
  EXPECT_EQ(m["triangles_in"], 12);
  EXPECT_GT(m["triangles"].get<int>(), 12 * 16);    // split to bend
  EXPECT_LT(m["triangles"].get<int>(), 12 * 8192);  // but only along the skeleton (all edges: over 1.5 M)
  EXPECT_EQ(m["self_intersections"], 0);
  EXPECT_EQ(m["flipped_triangles"], 0);
  EXPECT_LT(m["scale"].get<double>(), 1.0);
  EXPECT_NE(r.err.find("shrunk to"), std::string::npos) << r.err;
  const auto gltf = nlohmann::json::parse(slurp(dir_ / "box" / "mesh_box_textured.gltf"));
  ASSERT_EQ(gltf["images"].size(), 1u);
  EXPECT_TRUE(fs::exists(dir_ / "box" / gltf["images"][0]["uri"].get<std::string>()));

  r = run("-q run " + samples + "/mesh_spider_leg.json -o " + (dir_ / "spider").string());
  ASSERT_EQ(r.code, 0) << r.err;
  m = nlohmann::json::parse(slurp(dir_ / "spider" / "report.json"))["deformation"]["sections"][0];
  EXPECT_EQ(m["parts"], nlohmann::json::array({"Bein1Li"}));
  const auto spider = nlohmann::json::parse(slurp(dir_ / "spider" / "mesh_spider_leg.gltf"));
  std::set<std::string> nodes;
  for (const auto& n : spider["nodes"]) nodes.insert(n.value("name", ""));
  for (const char* part : {"Bein1Li", "Bein1Re", "Kopf", "HLeib01"}) EXPECT_TRUE(nodes.count(part)) << part;
  EXPECT_GE(spider["images"].size(), 3u);
  const std::string mtl = slurp(dir_ / "spider" / "mesh_spider_leg.mtl");
  EXPECT_NE(mtl.find("map_Kd mesh_spider_leg_SpiderTex.jpg"), std::string::npos) << mtl;

  // A node that is not there is named with what is.
  auto scene = nlohmann::json::parse(slurp(samples + "/mesh_spider_leg.json"));
  scene["structure"]["node"] = "Bein9";
  r = run("-q run " + write("bad_node.json", scene.dump()).string() + " -o " + (dir_ / "bad").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("structure.node: the name of a node, object or group"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

#ifdef SERPENTINE_CGAL_MESHES
// The vertices of each object of an OBJ file ("o" records), in the file's units.
std::map<std::string, std::vector<std::array<double, 3>>> obj_objects(const std::string& text) {
  std::map<std::string, std::vector<std::array<double, 3>>> out;
  std::istringstream in(text);
  std::string line, name;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string tag;
    l >> tag;
    if (tag == "o") l >> name;
    if (tag != "v") continue;
    std::array<double, 3> v{};
    l >> v[0] >> v[1] >> v[2];
    out[name].push_back(v);
  }
  return out;
}

// CGAL's femur (a fat proximal femur whose flow skeleton wiggles inside it, and branches to the
// trochanter) and elephant (7 branches, 3 loops) laid along the curve: the skeleton is smoothed
// until its bends are no tighter than the bone is thick, the branches ride rigidly, and neither
// folds or throws a spike (every vertex stays within the structure's own reach of the curve); the
// femur all but does not cut through itself (CGAL's test), and where the elephant does it is said.
TEST_F(Cli, CgalsFemurAndElephantLieAlongTheCurveWithoutShards) {
  for (const std::string name : {"femur", "elephant"}) {
    // The sample, quicker: no comparison, no still, the mesh where the build put it.
    auto scene =
        nlohmann::json::parse(slurp(std::string(SERPENTINE_SAMPLES_DIR) + "/mesh_" + name + ".json"));
    scene["structure"]["mesh"] = std::string(SERPENTINE_CGAL_MESHES) + "/" + name + ".off";
    scene["deform"]["compare"] = false;
    scene["output"] = {{"still", false}, {"gltf", false}};
    const fs::path out = dir_ / name;
    const Result r = run("-q run " + write(name + ".json", scene.dump()).string() + " -o " + out.string());
    ASSERT_EQ(r.code, 0) << r.err;
    const auto report = nlohmann::json::parse(slurp(out / "report.json"))["deformation"];
    const auto m = report["sections"][0];
    EXPECT_EQ(m["flipped_triangles"], 0) << name << m.dump();
    // The femur comes out all but clean. The elephant's flow skeleton varies from run to run (CGAL orders
    // its edge collapses by address), and so does how much of it a rigid leg or head cuts through
    // where it meets the body: 0 to 16% of its triangles seen. Whatever it is, it is counted and
    // said.
    ASSERT_FALSE(m["self_intersections"].is_null()) << name;
    if (name == "femur") {  // 0 in 7 runs, 4 pairs of 10k triangles in another
      EXPECT_LE(m["self_intersections"].get<double>(), 1e-3 * m["triangles"].get<double>()) << m.dump();
    }
    if (m["self_intersections"].get<int>() > 0) {
      EXPECT_NE(r.err.find("self-intersecting triangle pairs"), std::string::npos) << r.err;
    }
    EXPECT_GT(m["branch_vertices"].get<int>(), 100) << name;
    EXPECT_NE(r.err.find("ride along rigidly"), std::string::npos) << r.err;
    const auto objects = obj_objects(slurp(out / (name + ".obj")));
    ASSERT_TRUE(objects.count(name) && objects.count("snaking_curve")) << name;
    // The structure's reach about its skeleton (mm, as laid) against each vertex's distance from
    // the curve (the OBJ is in metres).
    const double reach = 1e-3 * report["radius_max"].get<double>() * m["scale"].get<double>();
    const auto& curve = objects.at("snaking_curve");
    double worst = 0;
    for (const auto& v : objects.at(name)) {
      double d = 1e9;
      for (const auto& c : curve) d = std::min(d, std::hypot(v[0] - c[0], v[1] - c[1], v[2] - c[2]));
      worst = std::max(worst, d);
    }
    EXPECT_LT(worst, 1.05 * reach) << name << ": a vertex flew off the curve";
  }
}
#endif

// The coaxial cable swept from its cross-section image: four colours as the four layers, each
// section stripping the outermost; a layers block that does not match the image is refused.
TEST_F(Cli, CrossSectionImageSweepsTheCoax) {
  const std::string sample = std::string(SERPENTINE_SAMPLES_DIR) + "/coax_image_sweep.json";
  auto scene = nlohmann::json::parse(slurp(sample));
  scene["cross_section"]["image"] = std::string(SERPENTINE_SAMPLES_DIR) + "/images/coax_section.png";
  scene["cross_section"]["voxel_size"] = 0.6;  // coarse: quick
  scene["output"] = {{"still", false}, {"gltf", false}, {"obj", false}};
  const Result r = run("-q run " + write("coax.json", scene.dump()).string() + " -o " + dir_.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto c = nlohmann::json::parse(slurp(dir_ / "report.json"))["cross_section"];
  ASSERT_EQ(c["layers"].size(), 4u);
  const std::vector<std::string> names{"jacket", "shield", "dielectric", "copper"};
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(c["layers"][i]["name"], names[i]);
  EXPECT_NEAR(c["layers"][0]["outer_radius"].get<double>(), 7.5, 0.15);
  EXPECT_NEAR(c["layers"][3]["outer_radius"].get<double>(), 3.42, 0.15);
  ASSERT_EQ(c["parts"].size(), 10u);  // 4 + 3 + 2 + 1
  EXPECT_EQ(c["parts"][9]["layer"], "copper");
  EXPECT_EQ(c["parts"][9]["section"], 3);
  scene["layers"].erase(3);
  const Result bad =
      run("-q run " + write("bad.json", scene.dump()).string() + " -o " + (dir_ / "bad").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("layers: as many layers as"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

// The coaxial cable's label volume, deformed with its nested labels stripped one per section.
TEST_F(Cli, DeformStripsNestedLabelsOnePerSection) {
  const std::string sample = std::string(SERPENTINE_SAMPLES_DIR) + "/coax_volume_sections.json";
  const Result r = run("-q deform " + sample + " --name coax -o " + dir_.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto report = nlohmann::json::parse(slurp(dir_ / "report.json"));
  const auto& d = report["deformation"];
  EXPECT_LT(d["grid_vs_vertex_hausdorff_voxels"].get<double>(), 1.0);
  EXPECT_TRUE(d["fold_over"].empty()) << d["fold_over"].dump();
  EXPECT_NEAR(d["volume_ratio"].get<double>(), 1.0, 0.03);  // preserve_volume
  std::vector<std::string> parts;
  for (const auto& s : d["sections"])
    parts.push_back(std::to_string(s["section"].get<int>()) + "/" + s["layer"].get<std::string>());
  const std::vector<std::string> expected{"0/jacket",     "0/shield", "0/insulation", "0/core", "1/shield",
                                          "1/insulation", "1/core",   "2/insulation", "2/core", "3/core"};
  EXPECT_EQ(parts, expected);
  for (const auto& s : d["sections"]) EXPECT_TRUE(s["watertight"].get<bool>()) << s.dump();
}

TEST_F(Cli, DeformErrorsAreOneLineWithNothingWritten) {
  const std::string vessel = std::string(SERPENTINE_SAMPLES_DIR) + "/volumes/vessel_labels.nrrd";
  const std::string base = R"({"curve": {"box": [100, 100, 500, 400], "grid": [2, 3], "start": [100, 100],
    "end": [500, 400]}, )";
  struct Case {
    std::string json, field;
  };
  const std::vector<Case> cases{
      {base + R"("sections": [{"source": "structure"}]})", "sections[0].source"},
      {base +
           R"("sections": [{"source": "structure"}, {}, {"source": "structure"}], "structure": {"volume": ")" +
           vessel + R"(", "labels": [2]}})",
       "sections[2].source"},
      {base + R"("sections": [{"source": "structure"}], "structure": {"volume": ")" + vessel +
           R"(", "mesh": "a.obj", "labels": [2]}})",
       "structure.mesh"},
      {base + R"("sections": [{"source": "structure"}], "structure": {"mesh": "a.obj"},
         "deform": {"skeleton": "thinning"}})",
       "deform.skeleton"},
      {base + R"("sections": [{"level": 1}]})", "sections[0].level"},
      {base + R"("sections": [{"source": "structure"}], "structure": {"volume": ")" + vessel +
           R"(", "labels": [2]}, "deform": {"strip_labels": true}})",
       "deform.strip_labels"},
      {base + R"("sections": [{"source": "structure", "strip": 1}], "structure": {"volume": ")" + vessel +
           R"(", "labels": [2]}})",
       "sections[0].strip"},
      {base + R"("sections": [{}]})", "sections"},  // nothing to deform
      {base + R"("sections": [{"source": "structure"}], "structure": {"mesh": "missing.obj"}})",
       "missing.obj"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const fs::path file = write("bad" + std::to_string(i) + ".json", cases[i].json);
    const fs::path out = dir_ / ("out" + std::to_string(i));
    const Result r = run("deform " + file.string() + " -o " + out.string());
    EXPECT_EQ(r.code, 2) << cases[i].json << "\n" << r.err;
    EXPECT_NE(r.err.find(cases[i].field), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << out;
  }
}

TEST_F(Cli, SculptDrillsTheMriHeadWithoutTouchingTheProtectedBrain) {
  const Result r = run(std::string("-q sculpt ") + SERPENTINE_SAMPLES_DIR + "/mri_head_drill.json -o " +
                       dir_.string() + " --spp 1");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"sculpt.vdb", "removed.nii.gz", "before.png", "after.png"})
    EXPECT_TRUE(fs::exists(dir_ / f)) << f;
  // removed.nii.gz is a 0/1 volume on the labels' grid (the constraint itself is tested voxel by
  // voxel in test_sculpt); the removed voxels mesh to a closed surface.
  const Result info = run("volume info --json " + (dir_ / "removed.nii.gz").string());
  ASSERT_EQ(info.code, 0) << info.err;
  const auto j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["dims"], nlohmann::json({128, 128, 62}));
  EXPECT_EQ(j["range"], nlohmann::json({0.0, 1.0}));
  EXPECT_GT(j["labels"][1]["voxels"].get<int>(), 10000);
  const Result outer = run("volume mesh " + (dir_ / "removed.nii.gz").string() + " --iso 1 -o " +
                           (dir_ / "removed.obj").string());
  EXPECT_EQ(outer.code, 0) << outer.err;
}
