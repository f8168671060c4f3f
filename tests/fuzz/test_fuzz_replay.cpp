// The fuzz targets of fuzz/ replayed by the default test suite (the normal build, no
// libFuzzer): every seed (fuzz/corpus/T) and every saved crash input (fuzz/regression/T) goes
// through its target, which must come back without an exception other than facet::Error
// (which the target swallows: a clean refusal) and without crashing. A crash found by
// scripts/fuzz.sh is fixed, then its input is copied into fuzz/regression/T so that it stays
// fixed here.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/targets.h"
#include "support/test_paths.h"

namespace fs = std::filesystem;

namespace {

std::vector<std::string> inputs_of(const std::string& target) {
  std::vector<std::string> files;
  for (const char* kind : {"corpus", "regression"}) {
    fs::path dir = fs::path(facet::test::source_dir()) / "fuzz" / kind / target;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().filename().string()[0] != '.') files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// `also`: another target whose seeds and saved inputs it replays too.
void replay(const std::string& name, const std::string& also = "") {
  const facet::fuzz::Target* t = nullptr;
  for (const auto& k : facet::fuzz::kTargets)
    if (name == k.name) t = &k;
  REQUIRE(t);
  auto files = inputs_of(name);
  if (!also.empty())
    for (auto& f : inputs_of(also)) files.push_back(f);
  CHECK(!files.empty());
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::vector<uint8_t> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    INFO("fuzz_" << name << " on " << f);
    CHECK_NOTHROW(t->run(data.data(), data.size()));
  }
}

}  // namespace

TEST_CASE("fuzz replay: RGL tensor files", "[fuzz]") { replay("rgl"); }
TEST_CASE("fuzz replay: MERL files", "[fuzz]") { replay("merl"); }
TEST_CASE("fuzz replay: the MERL parser on a reduced table", "[fuzz]") { replay("merl_reduced"); }
TEST_CASE("fuzz replay: .fbrdf files", "[fuzz]") { replay("fbrdf"); }
TEST_CASE("fuzz replay: scene files", "[fuzz]") { replay("scene"); }
TEST_CASE("fuzz replay: OBJ files", "[fuzz]") { replay("obj"); }
TEST_CASE("fuzz replay: EXR headers and pixels (compare, merge)", "[fuzz]") { replay("exr"); }
TEST_CASE("fuzz replay: the EXR header walk alone, its corpus and the EXR target's inputs", "[fuzz]") {
  replay("exr_header", "exr");
}
