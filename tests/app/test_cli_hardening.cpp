// Issue 11 (hardening) through the `facet` executable, one test per class of bad input: what
// crashed, what was silently accepted, what hung, what lost or clobbered an output, and what
// gave an unclear message. Each asserts the exit status, that the message names the file, the
// key and the value, and that every file that existed before the command is unchanged (and
// nothing new is left behind). Issue 22, item 10: `facet run`, `facet batch summary` and
// `facet batch merge` killed at any point leave one run's complete outputs, the previous or
// the new, and the next run removes the killed runs' staging folders.
#include <catch2/catch.hpp>

#include <OpenImageIO/imageio.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "facet_cli.h"
#include "renderer/image/image.h"
#include "support/test_paths.h"

using namespace facet;
using Catch::Contains;
using Strings = std::vector<std::string>;
namespace fs = std::filesystem;

namespace {

/// Every file and folder under dir (relative path → content, "<dir>" for folders).
std::map<std::string, std::string> snapshot(const std::string& dir) {
  std::map<std::string, std::string> s;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    std::string rel = fs::relative(e.path(), dir).string();
    if (e.is_directory()) {
      s[rel] = "<dir>";
    } else {
      std::ifstream in(e.path(), std::ios::binary);
      s[rel] = std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    }
  }
  return s;
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

/// A valid small scene around the given shapes (a diffuse material "m"), 4×4 pixels, 1 spp.
std::string scene_with(const std::string& shapes, const std::string& extra = "") {
  return R"({"film": {"width": 4, "height": 4}, "integrator": {"spp": 1}, )" + extra +
         R"("materials": {"m": {"type": "diffuse"}}, "shapes": )" + shapes + "}";
}
const char* kSphere = R"([{"type": "sphere", "radius": 1, "material": "m"}])";

/// Existing outputs that a failed command must leave alone.
void existing_outputs(const std::string& dir) {
  write_text(dir + "/out.exr", "previous exr");
  write_text(dir + "/out.png", "previous png");
}

/// An EXR with `channels` channels (1 to 4) of value 0.5 through OpenImageIO directly.
void write_exr_channels(const std::string& path, int channels, int w = 4, int h = 4) {
  OIIO::ImageSpec spec(w, h, channels, OIIO::TypeDesc::FLOAT);
  std::vector<float> px(size_t(w) * h * channels, 0.5f);
  auto out = OIIO::ImageOutput::create(path);
  REQUIRE(out);
  REQUIRE(out->open(path, spec));
  REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  out->close();
}

/// Failed: exit 1, one "facet: error:" line holding every one of `parts`, files unchanged.
void check_refused(const test::CliResult& r, const std::map<std::string, std::string>& before,
                   const std::string& dir, std::initializer_list<std::string> parts) {
  INFO(r.err);
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Contains("facet: error:"));
  for (const auto& p : parts) CHECK_THAT(r.err, Contains(p));
  CHECK(snapshot(dir) == before);
}

}  // namespace

TEST_CASE("hardening, crash: OBJ normal and texture indices out of range, a scene number beyond float", "[app]") {
  std::string dir = test::scratch_dir("harden_crash");
  existing_outputs(dir);
  write_text(dir + "/tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//9 2//9 3//9\n");
  write_text(dir + "/uv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/2 2/2 3/2\n");
  write_text(dir + "/huge.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999\n");
  write_text(dir + "/a.json", scene_with(R"([{"type": "obj", "file": "tri.obj", "material": "m"}])"));
  write_text(dir + "/b.json", scene_with(R"([{"type": "obj", "file": "uv.obj", "material": "m"}])"));
  write_text(dir + "/c.json", scene_with(R"([{"type": "obj", "file": "huge.obj", "material": "m"}])"));
  write_text(dir + "/d.json", scene_with(kSphere, R"("camera": {"position": [0, 0, 1e39]}, )"));
  auto before = snapshot(dir);
  check_refused(test::run_facet({"render", "a.json", "-o", "out"}, dir), before, dir,
                {"a.json", "shapes[0].file", "tri.obj line 5", "normal index 9", "1 normal"});
  check_refused(test::run_facet({"render", "b.json", "-o", "out"}, dir), before, dir,
                {"b.json", "uv.obj line 5", "texture-coordinate index 2"});
  check_refused(test::run_facet({"render", "c.json", "-o", "out"}, dir), before, dir,
                {"huge.obj line 4", "vertex index is too large"});
  check_refused(test::run_facet({"render", "d.json", "-o", "out"}, dir), before, dir,
                {"d.json", "key 'camera.position[2]'", "1e+39", "float"});
}

TEST_CASE("hardening, crash: --threads far beyond the machine is capped, with a note", "[app]") {
  std::string dir = test::scratch_dir("harden_threads");
  write_text(dir + "/s.json", scene_with(kSphere));
  auto r = test::run_facet({"render", "s.json", "-o", "img", "--threads", "100000"}, dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.err, Contains("--threads 100000 is more than this machine's"));
  auto run = test::run_facet({"run", "s.json", "-o", "run", "--threads", "100000", "--spp", "1"}, dir);
  INFO(run.err);
  CHECK(run.status == 0);
  CHECK_THAT(run.err, Contains("--threads 100000"));
  CHECK(fs::is_regular_file(dir + "/run/reference.exr"));
}

TEST_CASE("hardening, silent accept: NaN vertices and normals, off-by-one indices, overflowing transforms", "[app]") {
  std::string dir = test::scratch_dir("harden_silent_obj");
  existing_outputs(dir);
  write_text(dir + "/nanv.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
  write_text(dir + "/nann.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn nan 0 1\nf 1//1 2//1 3//1\n");
  write_text(dir + "/off.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 1 0\nvn 1 0 0\nf 1//4 2//4 3//4\n");
  write_text(dir + "/ok.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  auto obj_scene = [&](const std::string& name, const std::string& obj, const std::string& transform = "") {
    write_text(dir + "/" + name, scene_with(R"([{"type": "obj", "file": ")" + obj + R"(", "material": "m")" +
                                            transform + "}]"));
  };
  obj_scene("nanv.json", "nanv.obj");
  obj_scene("nann.json", "nann.obj");
  obj_scene("off.json", "off.obj");
  obj_scene("big.json", "ok.obj", R"(, "transform": {"scale": 1e6, "translate": [3e5, 0, 0]})");
  write_text(dir + "/r.json", scene_with(R"([{"type": "sphere", "radius": 1e39, "material": "m"}])"));
  auto before = snapshot(dir);
  check_refused(test::run_facet({"render", "nanv.json", "-o", "out"}, dir), before, dir,
                {"nanv.obj line 2", "'nan'", "not a finite number"});
  check_refused(test::run_facet({"render", "nann.json", "-o", "out"}, dir), before, dir,
                {"nann.obj line 4", "'nan'", "not a finite number"});
  check_refused(test::run_facet({"render", "off.json", "-o", "out"}, dir), before, dir,
                {"off.obj line 7", "normal index 4 is out of range: the file has 3 normals"});
  check_refused(test::run_facet({"render", "big.json", "-o", "out"}, dir), before, dir,
                {"big.json", "key 'shapes[0]'", "after the transform, outside ±1e+06"});
  check_refused(test::run_facet({"render", "r.json", "-o", "out"}, dir), before, dir,
                {"key 'shapes[0].radius'", "1e+39"});
}

TEST_CASE("hardening, silent accept: negative D65 scale, output under /proc, --preset bogus, 1- and 2-channel EXRs", "[app]") {
  std::string dir = test::scratch_dir("harden_silent_scene");
  existing_outputs(dir);
  write_text(dir + "/d65.json",
             scene_with(R"([{"type": "sphere", "radius": 1, "material": "m", "emission": {"type": "d65", "scale": -2}}])"));
  write_text(dir + "/proc.json", R"({"film": {"width": 4, "height": 4, "output": "/proc/facet-test/x"},
    "materials": {"m": {"type": "diffuse"}}, "shapes": [{"type": "sphere", "radius": 1, "material": "m"}]})");
  write_text(dir + "/s.json", scene_with(kSphere));
  write_exr_channels(dir + "/one.exr", 1);
  write_exr_channels(dir + "/two.exr", 2);
  write_exr_channels(dir + "/rgb.exr", 3);
  auto before = snapshot(dir);
  check_refused(test::run_facet({"render", "d65.json", "-o", "out"}, dir), before, dir,
                {"d65.json", "key 'shapes[0].emission.scale'", "got -2"});
  check_refused(test::run_facet({"render", "proc.json"}, dir), before, dir,
                {"proc.json", "key 'film.output'", "/proc/facet-test/x.exr", "cannot write in /proc"});
  auto bogus = test::run_facet({"run", "s.json", "-o", "run", "--preset", "bogus"}, dir);
  CHECK(bogus.status != 0);
  CHECK_THAT(bogus.err, Contains("--preset") && Contains("bogus") && Contains("paper"));
  CHECK(snapshot(dir) == before);  // nothing was made, not even the run folder
  check_refused(test::run_facet({"compare", "one.exr", "rgb.exr", "-o", "h.png"}, dir), before, dir,
                {"one.exr: 1 channel (Y); expected at least 3 (R, G, B)"});
  check_refused(test::run_facet({"compare", "rgb.exr", "two.exr", "-o", "h.png"}, dir), before, dir,
                {"two.exr: 2 channels", "expected at least 3"});
}

TEST_CASE("hardening, hang: an EXR header claiming a huge data window in a small file is refused at once", "[app]") {
  std::string dir = test::scratch_dir("harden_hang");
  render::Image img(3, 2, 3);
  for (auto& v : img.pixels) v = 0.5f;
  render::write_exr(dir + "/a.exr", img);
  // Patch the data window (box2i after "dataWindow\0box2i\0" and its size) to 60001 × 4.
  std::ifstream in(dir + "/a.exr", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const std::string tag("dataWindow\0box2i\0", 17);
  size_t at = bytes.find(tag);
  REQUIRE(at != std::string::npos);
  int32_t box[4] = {0, 0, 60000, 3};
  std::memcpy(&bytes[at + tag.size() + 4], box, sizeof box);
  test::write_bytes(dir + "/forged.exr", bytes);
  auto before = snapshot(dir);
  auto t0 = std::chrono::steady_clock::now();
  check_refused(test::run_facet({"compare", "forged.exr", "a.exr", "-o", "h.png"}, dir), before, dir,
                {"forged.exr", "60001x4", "2048:1", "corrupt or forged header"});
  check_refused(test::run_facet({"merge", "forged.exr", "-o", "m"}, dir), before, dir, {"forged.exr", "60001x4"});
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 30.0);
}

TEST_CASE("hardening, lost output: a failed command leaves every existing file as it was", "[app]") {
  std::string dir = test::scratch_dir("harden_outputs");
  write_text(dir + "/s.json", scene_with(kSphere));
  write_text(dir + "/X.exr", "previous render");
  fs::create_directories(dir + "/X.png");
  write_exr_channels(dir + "/A.exr", 3);
  write_exr_channels(dir + "/B.exr", 3);
  auto before = snapshot(dir);
  // render -o X with X.png a folder: refused before the render, X.exr untouched.
  check_refused(test::run_facet({"render", "s.json", "-o", "X"}, dir), before, dir, {"-o", "X.png is a folder"});
  // compare: an output that is also an input is refused (-o, --json, --side-by-side).
  check_refused(test::run_facet({"compare", "A.exr", "B.exr", "-o", "A.exr"}, dir), before, dir,
                {"-o: A.exr is also an input (A)"});
  check_refused(test::run_facet({"compare", "A.exr", "B.exr", "--json", "./B.exr"}, dir), before, dir,
                {"--json: ./B.exr is also an input (B)"});
  check_refused(test::run_facet({"compare", "A.exr", "B.exr", "-o", "h.png", "--side-by-side", "h.png"}, dir), before,
                dir, {"--side-by-side: h.png is also the output of -o"});
  // --json into a missing folder: fails before the heatmap PNG is written.
  check_refused(test::run_facet({"compare", "A.exr", "B.exr", "-o", "h.png", "--json", "missing/s.json"}, dir), before,
                dir, {"--json", "missing/s.json", "does not exist"});
  // merge -o naming one of its parts.
  auto r = test::run_facet({"render", "s.json", "-o", "part"}, dir);
  REQUIRE(r.status == 0);
  auto with_part = snapshot(dir);
  check_refused(test::run_facet({"merge", "part.exr", "-o", "part"}, dir), with_part, dir,
                {"-o: ", "part.exr is also an input"});
}

TEST_CASE("hardening, unclear message: 1e400, a resolution of 2^31, a material naming itself, a key given twice", "[app]") {
  std::string dir = test::scratch_dir("harden_messages");
  existing_outputs(dir);
  write_text(dir + "/big.json", scene_with(kSphere, R"("camera": {"position": [0, 0, 1e400]}, )"));
  write_text(dir + "/res.json", R"({"film": {"width": 2147483648, "height": 4},
    "materials": {"m": {"type": "diffuse"}}, "shapes": [{"type": "sphere", "radius": 1, "material": "m"}]})");
  write_text(dir + "/self.json", R"({"materials": {"m": {"type": "measured", "file": "self.json"}},
    "shapes": [{"type": "sphere", "radius": 1, "material": "m"}]})");
  write_text(dir + "/twice.json", scene_with(kSphere, R"("camera": {"fov": 30, "fov": 40}, )"));
  auto before = snapshot(dir);
  check_refused(test::run_facet({"render", "big.json", "-o", "out"}, dir), before, dir,
                {"big.json", "key 'camera.position[2]'", "1e400", "too large"});
  check_refused(test::run_facet({"render", "res.json", "-o", "out"}, dir), before, dir,
                {"res.json", "key 'film.width'", "[1, 16384]", "got 2147483648"});
  check_refused(test::run_facet({"render", "self.json", "-o", "out"}, dir), before, dir,
                {"self.json: key 'materials.m.file'", "names the scene file itself"});
  check_refused(test::run_facet({"render", "twice.json", "-o", "out"}, dir), before, dir,
                {"twice.json", "key 'camera.fov'", "given twice"});
}

TEST_CASE("hardening: the whole scene is checked before a material is loaded", "[app]") {
  // A compressed material (a fit: minutes on a real file) and a bad shape after it: the shape's
  // error comes first, before any fit or cache is touched.
  std::string dir = test::scratch_dir("harden_order");
  auto m = test::run_facet({"measure", "--model", "lambertian", "--preset", "small", "--isotropic", "--rgb", "-o", "l.bsdf"}, dir);
  REQUIRE(m.status == 0);
  write_text(dir + "/s.json", R"({"materials": {"c": {"type": "compressed", "file": "l.bsdf"}},
    "shapes": [{"type": "sphere", "radius": 1, "material": "c"}, {"type": "sphere", "radius": -1, "material": "c"}]})");
  // The same with a mesh that does not exist, and with a typo in an analytic model's parameter
  // (which only the model registry knows).
  write_text(dir + "/mesh.json", R"({"materials": {"c": {"type": "compressed", "file": "l.bsdf"}},
    "shapes": [{"type": "sphere", "radius": 1, "material": "c"}, {"type": "obj", "file": "nope.obj", "material": "c"}]})");
  write_text(dir + "/param.json", R"({"materials": {"c": {"type": "compressed", "file": "l.bsdf"},
    "g": {"type": "ggx_conductor", "alpah": 0.3}},
    "shapes": [{"type": "sphere", "radius": 1, "material": "c"}, {"type": "disk", "radius": 1, "material": "g"}]})");
  auto before = snapshot(dir);
  auto t0 = std::chrono::steady_clock::now();
  check_refused(test::run_facet({"render", "s.json", "-o", "out"}, dir), before, dir,
                {"s.json", "key 'shapes[1].radius'", "got -1"});
  check_refused(test::run_facet({"render", "mesh.json", "-o", "out"}, dir), before, dir,
                {"mesh.json", "key 'shapes[1].file'", "nope.obj"});
  check_refused(test::run_facet({"render", "param.json", "-o", "out"}, dir), before, dir,
                {"param.json", "key 'materials.g'", "alpah"});
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 10.0);
}

TEST_CASE("all or nothing: facet run killed at any point leaves the previous complete set of outputs or the new one",
          "[app]") {
  std::string dir = test::scratch_dir("harden_run_atomic");
  // A measured material: the run renders, fits, renders again, plots, writing as it goes (a
  // kill between two outputs left a mix of two runs before).
  auto m = test::run_facet({"measure", "--model", "lambertian", "--preset", "small", "--isotropic", "-o", "m.bsdf"}, dir);
  REQUIRE(m.status == 0);
  write_text(dir + "/s.json", R"({"film": {"width": 32, "height": 32}, "integrator": {"spp": 1},
    "materials": {"m": {"type": "measured", "file": "m.bsdf"}},
    "shapes": [{"type": "sphere", "radius": 1, "material": "m"}], "environment": {"type": "studio"}})");
  const Strings common{"-o", "run", "--preset", "tiny", "--cache", "cache"};
  auto run_args = [&](const std::string& spp) {
    Strings a{"run", "s.json"};
    a.insert(a.end(), common.begin(), common.end());
    a.insert(a.end(), {"--spp", spp});
    return a;
  };
  // The set's spp, read from each of its files: they must agree (one run's outputs).
  auto set_spp = [&](const std::string& out) -> int {
    for (const char* f : {"reference.exr", "compressed.exr", "heatmap.png", "report.json", "report.md"})
      if (!fs::exists(out + "/" + f)) return -1;
    std::ifstream in(out + "/report.json");
    const std::string js((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t at = js.find("\n  \"spp\":");  // the run's own, at the top level
    if (at == std::string::npos) return -3;
    const int report_spp = std::stoi(js.substr(at + 9));
    const int reference_spp = std::stoi(render::read_image_header(out + "/reference.exr").meta.at("facet:spp"));
    const int compressed_spp = std::stoi(render::read_image_header(out + "/compressed.exr").meta.at("facet:spp"));
    std::ifstream md(out + "/report.md");
    const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
    const bool md_agrees = text.find(", " + std::to_string(report_spp) + " spp;") != std::string::npos;
    return report_spp == reference_spp && report_spp == compressed_spp && md_agrees ? report_spp : -2;
  };
  REQUIRE(test::run_facet(run_args("4"), dir).status == 0);
  REQUIRE(set_spp(dir + "/run") == 4);
  write_text(dir + "/run/mine.txt", "a file of the user's, kept");
  // How long the new run takes (its fit cached), then kills spread over it.
  const auto t0 = std::chrono::steady_clock::now();
  REQUIRE(test::run_facet(run_args("16"), dir).status == 0);
  const double full = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  REQUIRE(set_spp(dir + "/run") == 16);
  REQUIRE(test::run_facet(run_args("4"), dir).status == 0);  // back to the first set
  int old_sets = 0, new_sets = 0;
  for (int k = 0; k < 8; ++k) {
    const double at = full * (k + 0.5) / 8;
    std::string cmd = "cd '" + dir + "' && timeout -s KILL " + std::to_string(at) + " '" + test::facet_executable() + "' -q";
    for (const auto& a : run_args("16")) cmd += " '" + a + "'";
    (void)std::system((cmd + " > /dev/null 2>&1").c_str());
    const int spp = set_spp(dir + "/run");
    INFO("killed after " << at << " s of " << full << ": the set's spp " << spp);
    CHECK((spp == 4 || spp == 16));
    old_sets += spp == 4;
    new_sets += spp == 16;
    CHECK(fs::exists(dir + "/run/mine.txt"));
    if (spp == 16) REQUIRE(test::run_facet(run_args("4"), dir).status == 0);  // the first set again
  }
  INFO(old_sets << " kills found the previous set, " << new_sets << " the new one");
  CHECK(old_sets > 0);  // at least one kill landed before the end
  // The killed runs' staging folders (.run.tmpPID-N) are removed by the next run.
  REQUIRE(test::run_facet(run_args("4"), dir).status == 0);
  for (const auto& name : test::folder_entries(dir)) {
    INFO(name);
    CHECK_FALSE(name.rfind(".run.tmp", 0) == 0);
  }
}

namespace {

/// A folder's set of outputs, as snapshot() reads it, but for the time an EXR was written
/// (OpenEXR's capDate attribute, blanked): the same inputs give the same set.
std::map<std::string, std::string> output_set(const std::string& dir) {
  auto s = snapshot(dir);
  const std::string cap("capDate\0string\0", 15);
  for (auto& [rel, content] : s) {
    const size_t at = content.find(cap);
    if (at == std::string::npos || at + 19 > content.size()) continue;
    int32_t n = 0;
    std::memcpy(&n, content.data() + at + 15, 4);
    if (n > 0 && at + 19 + size_t(n) <= content.size()) content.replace(at + 19, size_t(n), size_t(n), '0');
  }
  return s;
}

/// Put a snapshot's files back as the folder's only content.
void restore(const std::string& dir, const std::map<std::string, std::string>& snap) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& [rel, content] : snap) {
    if (content == "<dir>") fs::create_directories(fs::path(dir) / rel);
    else write_text((fs::path(dir) / rel).string(), content);
  }
}

/// `facet ARGS` (run in `dir`) writes a set of outputs in `set_dir`, over `previous`, another
/// complete set (the folder as an earlier run left it; read by output_set). Killed at points spread over the run,
/// the folder holds one set, whole: the previous or the new; and once a run completes, the
/// stages of the killed runs are gone. `max_status`: what a complete run may exit with (the
/// summary fails, after writing, while a fit is missing).
void check_all_or_nothing(const std::string& dir, const Strings& args, const std::string& set_dir,
                          const std::map<std::string, std::string>& previous, int max_status) {
  auto run = [&] {
    auto r = test::run_facet(args, dir);
    INFO(r.err);
    REQUIRE((r.status >= 0 && r.status <= max_status));
  };
  restore(set_dir, previous);
  const auto t0 = std::chrono::steady_clock::now();
  run();
  const double full = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto next = output_set(set_dir);
  REQUIRE(next != previous);
  int kept = 0, replaced = 0;
  const int kills = 16;
  for (int k = 0; k < kills; ++k) {
    restore(set_dir, previous);
    const double at = full * (k + 0.5) / kills;
    std::string cmd = "cd '" + dir + "' && timeout -s KILL " + std::to_string(at) + " '" + test::facet_executable() + "' -q";
    for (const auto& x : args) cmd += " '" + x + "'";
    (void)std::system((cmd + " > /dev/null 2>&1").c_str());
    const auto s = fs::exists(set_dir) ? output_set(set_dir) : std::map<std::string, std::string>{};
    INFO("killed after " << at << " s of " << full);
    CHECK((s == previous || s == next));
    kept += s == previous;
    replaced += s == next;
  }
  INFO(kept << " kills found the previous set, " << replaced << " the new one");
  CHECK(kept > 0);  // at least one kill landed before the end
  run();
  CHECK(output_set(set_dir) == next);
  const std::string stage_head = "." + fs::path(set_dir).filename().string() + ".tmp";
  for (const auto& name : test::folder_entries(fs::path(set_dir).parent_path().string())) {
    INFO(name);
    CHECK_FALSE(name.rfind(stage_head, 0) == 0);  // the killed runs' stages were removed
  }
}

std::string jobs_of(const std::string& plan) {
  std::ifstream in(plan + "/jobs.txt");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void run_jobs(const std::string& plan) {
  std::istringstream jobs(jobs_of(plan));
  for (std::string line; std::getline(jobs, line);)
    if (!line.empty()) REQUIRE(std::system(line.c_str()) == 0);
}

}  // namespace

TEST_CASE("all or nothing: facet batch summary killed at any point leaves the previous complete summary or the new one",
          "[app]") {
  std::string dir = test::scratch_dir("harden_summary_atomic");
  fs::create_directories(dir + "/mats");
  for (const Strings& m : {Strings{"--model", "lambertian", "--isotropic", "--rgb", "-o", "mats/a.bsdf"},
                           Strings{"--model", "plastic", "--rgb", "-o", "mats/b.bsdf"},
                           Strings{"--model", "ggx_conductor", "--param", "alpha=0.3", "-o", "mats/c.bsdf"}}) {
    Strings a{"measure", "--preset", "small"};
    a.insert(a.end(), m.begin(), m.end());
    REQUIRE(test::run_facet(a, dir).status == 0);
  }
  REQUIRE(test::run_facet({"batch", "fit", "mats", "-o", "fits", "--preset", "tiny"}, dir).status == 0);
  run_jobs(dir + "/fits");
  // The previous summary: the third fit's result missing (a row that says so, no point on the
  // plot; the summary fails after writing); the new one: every fit done.
  const std::string result = dir + "/fits/results/2.json", aside = dir + "/2.json";
  fs::rename(result, aside);
  REQUIRE(test::run_facet({"batch", "summary", "fits"}, dir).status == 1);
  const auto previous = output_set(dir + "/fits/summary");
  fs::rename(aside, result);
  check_all_or_nothing(dir, {"batch", "summary", "fits"}, dir + "/fits/summary", previous, 0);
  CHECK(fs::exists(dir + "/fits/summary/summary.csv"));
  CHECK(fs::exists(dir + "/fits/summary/summary.png"));
}

TEST_CASE("all or nothing: facet batch merge killed at any point leaves the previous complete merge or the new one",
          "[app]") {
  std::string dir = test::scratch_dir("harden_merge_atomic");
  // Two plans of the same scene but its colour: the previous merge is the other plan's.
  for (const auto& [plan, colour] : {std::pair<std::string, std::string>{"render", "[0.6, 0.5, 0.3]"},
                                     {"other", "[0.2, 0.7, 0.4]"}}) {
    write_text(dir + "/" + plan + ".json", std::string(R"({"camera": {"position": [0, 0.4, 3], "look_at": [0, 0, 0], "fov": 40},
      "film": {"width": 512, "height": 512}, "integrator": {"spp": 2, "max_depth": 2, "seed": 5},
      "materials": {"m": {"type": "diffuse", "reflectance": )") + colour + R"(}},
      "shapes": [{"type": "sphere", "radius": 0.8, "material": "m"}], "environment": {"type": "studio"}})");
    REQUIRE(test::run_facet({"batch", "render", plan + ".json", "--parts", "2", "--spp", "2", "-o", plan}, dir).status == 0);
    run_jobs(dir + "/" + plan);
  }
  REQUIRE(test::run_facet({"batch", "merge", "other"}, dir).status == 0);
  const std::string p = dir + "/render";
  check_all_or_nothing(dir, {"batch", "merge", "render"}, p + "/merged", output_set(dir + "/other/merged"), 0);
  CHECK(fs::exists(p + "/merged/merged.exr"));
}
