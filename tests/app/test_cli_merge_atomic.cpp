// Issue 22, item 10, for `facet merge A.exr B.exr -o OUT`: its two loose outputs, OUT.exr and
// OUT.png, change together. Killed at each of its renames (a shim preloaded into `facet`,
// support/kill_at_rename.cpp) and at times spread over the command, it leaves the previous
// pair or the new one as a reader sees it (render::finish_render_write, which every reader
// of a render file calls first, completes a write killed after its commit point), never the
// new EXR beside the old PNG; the next merge removes what the killed ones left.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include "facet_cli.h"
#include "renderer/image/render_files.h"
#include "support/test_paths.h"

using namespace facet;
using Strings = std::vector<std::string>;
namespace fs = std::filesystem;

namespace {

void write_text(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// The pair OUT.exr + OUT.png as bytes, the EXR's write time (OpenEXR's capDate) blanked: the
/// same parts merge to the same pair. A missing file reads "<missing>".
std::pair<std::string, std::string> pair_of(const std::string& stem) {
  auto read = [](const std::string& p) { return fs::exists(p) ? contents(p) : std::string("<missing>"); };
  std::string exr = read(stem + ".exr");
  const std::string cap("capDate\0string\0", 15);
  const size_t at = exr.find(cap);
  if (at != std::string::npos && at + 19 <= exr.size()) {
    int32_t n = 0;
    std::memcpy(&n, exr.data() + at + 15, 4);
    if (n > 0 && at + 19 + size_t(n) <= exr.size()) exr.replace(at + 19, size_t(n), size_t(n), '0');
  }
  return {exr, read(stem + ".png")};
}

}  // namespace

TEST_CASE("all or nothing: facet merge killed at any point leaves the previous complete OUT.exr + OUT.png or the new pair",
          "[app]") {
  std::string dir = test::scratch_dir("merge_atomic");
  // Two renders of two halves of the samples each; the previous pair is the other scene's merge.
  for (const auto& [name, colour] : {std::pair<std::string, std::string>{"new", "[0.6, 0.5, 0.3]"},
                                     {"old", "[0.2, 0.7, 0.4]"}}) {
    write_text(dir + "/" + name + ".json", R"({"camera": {"position": [0, 0.4, 3], "look_at": [0, 0, 0], "fov": 40},
      "film": {"width": 256, "height": 256}, "integrator": {"spp": 2, "max_depth": 2, "seed": 5},
      "materials": {"m": {"type": "diffuse", "reflectance": )" + colour + R"(}},
      "shapes": [{"type": "sphere", "radius": 0.8, "material": "m"}], "environment": {"type": "studio"}})");
    for (const char* first : {"0", "2"})
      REQUIRE(test::run_facet({"render", name + ".json", "--spp", "2", "--first-sample", first, "-o",
                               name + "_" + first}, dir).status == 0);
  }
  fs::create_directories(dir + "/o");
  const std::string out = dir + "/o/out";
  const Strings merge_new{"merge", "new_0.exr", "new_2.exr", "-o", "o/out"};
  REQUIRE(test::run_facet({"merge", "old_0.exr", "old_2.exr", "-o", "o/out"}, dir).status == 0);
  const auto previous = pair_of(out);
  const std::string previous_exr = contents(out + ".exr"), previous_png = contents(out + ".png");
  auto restore_previous = [&] {
    fs::remove_all(dir + "/o");
    fs::create_directories(dir + "/o");
    write_text(out + ".exr", previous_exr);
    write_text(out + ".png", previous_png);
  };
  REQUIRE(test::run_facet(merge_new, dir).status == 0);
  const auto next = pair_of(out);
  REQUIRE(next != previous);
  REQUIRE(next.first != previous.first);
  REQUIRE(next.second != previous.second);

  // What a reader sees once the folder is left as the kill left it: a whole pair.
  auto check_pair = [&](const std::string& when) -> int {
    INFO(when);
    const auto raw = pair_of(out);
    const bool journal = fs::exists(render::render_journal(out));
    if (!journal) CHECK((raw == previous || raw == next));  // nothing to complete: whole as it lies
    render::finish_render_write(out + ".exr");
    CHECK_FALSE(fs::exists(render::render_journal(out)));
    const auto seen = pair_of(out);
    CHECK((seen == previous || seen == next));
    return seen == previous ? 0 : seen == next ? 1 : -1;
  };

  // Killed at each rename the merge makes (the journal, then the EXR, then the PNG), then past
  // the last one (the run completes).
  std::string asan = std::getenv("ASAN_OPTIONS") ? std::getenv("ASAN_OPTIONS") : "";
  int found[2] = {0, 0}, killed = 0;
  for (int n = 1; n <= 8; ++n) {
    restore_previous();
    auto r = test::run_facet(merge_new, dir, {"LD_PRELOAD=" FACET_KILL_SHIM, "FACET_KILL_AT_RENAME=" + std::to_string(n),
                                              "ASAN_OPTIONS=" + asan + (asan.empty() ? "" : ":") + "verify_asan_link_order=0"});
    const int k = check_pair("killed at rename " + std::to_string(n) + ", exit status " + std::to_string(r.status));
    if (k >= 0) ++found[k];
    if (r.status == 128 + 9) {
      ++killed;
    } else {
      INFO(r.err);
      CHECK(r.status == 0);
      CHECK(k == 1);
      break;
    }
  }
  INFO(found[0] << " kills found the previous pair, " << found[1] << " the new one");
  CHECK(killed >= 2);  // at least the commit and one of the pair's renames
  CHECK(found[0] > 0);

  // Killed at times spread over the whole command.
  restore_previous();
  const auto t0 = std::chrono::steady_clock::now();
  REQUIRE(test::run_facet(merge_new, dir).status == 0);
  const double full = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (int k = 0; k < 6; ++k) {
    restore_previous();
    const double at = full * (k + 0.5) / 6;
    std::string cmd = "cd '" + dir + "' && timeout -s KILL " + std::to_string(at) + " '" + test::facet_executable() + "' -q";
    for (const auto& a : merge_new) cmd += " '" + a + "'";
    (void)std::system((cmd + " > /dev/null 2>&1").c_str());
    check_pair("killed after " + std::to_string(at) + " s of " + std::to_string(full));
  }

  // The next merge completes, and removes the temporaries of the killed ones (one killed at its
  // commit point leaves both).
  restore_previous();
  REQUIRE(test::run_facet(merge_new, dir, {"LD_PRELOAD=" FACET_KILL_SHIM, "FACET_KILL_AT_RENAME=1",
                                           "ASAN_OPTIONS=" + asan + (asan.empty() ? "" : ":") + "verify_asan_link_order=0"})
              .status == 128 + 9);
  CHECK(test::folder_entries(dir + "/o").size() > 2);  // the pair and what the kill left
  REQUIRE(test::run_facet(merge_new, dir).status == 0);
  CHECK(pair_of(out) == next);
  for (const auto& name : test::folder_entries(dir + "/o")) {
    INFO(name);
    CHECK((name == "out.exr" || name == "out.png"));
  }
}
