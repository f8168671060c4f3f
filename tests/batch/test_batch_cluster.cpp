// `facet batch` on a real scheduler (ctest label "slurm", run by .ci/run's own stage): a
// single-node SLURM cluster started here from Debian's packages (scripts/slurm-cluster.sh:
// munged, slurmctld, slurmd; root), a fit array of four tiny materials — one of them broken, so
// the failure is reported by name with its log and `submit.sh --missing` re-submits exactly
// that task — with its dependent summary, and a 4-part render with its dependent merge checked
// against a single-machine render. Then the same plans through GNU parallel (run-local.sh).
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "app/facet_cli.h"
#include "batch/batch_checks.h"
#include "support/test_paths.h"

using namespace facet;
using Catch::Contains;
using Strings = std::vector<std::string>;
namespace fs = std::filesystem;
using test::read_text;

namespace {

struct Shell {
  int status;
  std::string out;
};
/// `bash -c CMD` with stdout and stderr captured.
Shell shell(const std::string& cmd, const std::string& scratch) {
  const std::string out = scratch + "/shell.out";
  int rc = std::system(("( " + cmd + " ) > '" + out + "' 2>&1").c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : 128, read_text(out)};
}

/// The cluster of scripts/slurm-cluster.sh in DIR, stopped when this goes.
struct Cluster {
  std::string dir, conf, start_log;
  bool up = false;
  Cluster(const std::string& d, const std::string& scratch) : dir(d), conf(d + "/slurm.conf") {
    Shell s = shell(script() + " start '" + dir + "'", scratch);
    start_log = s.out;
    up = s.status == 0;
  }
  ~Cluster() { std::system((script() + " stop '" + dir + "'").c_str()); }
  static std::string script() {
    std::string s = "'";
    s += test::source_dir();
    s += "/scripts/slurm-cluster.sh'";
    return s;
  }
  std::string env() const { return "SLURM_CONF='" + conf + "' "; }
};

/// Wait until none of the jobs that PLAN/submit.sh submitted is in squeue (at most `seconds`).
bool wait_for_jobs(const Cluster& c, const std::string& plan, int seconds, const std::string& scratch) {
  std::stringstream ids(read_text(plan + "/logs/submitted.txt"));
  std::string id, list;
  while (ids >> id) {
    if (!list.empty()) list += ',';
    list += id;
  }
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  while (std::chrono::steady_clock::now() < end) {
    Shell q = shell(c.env() + "squeue -h -j " + list + " -o %i", scratch);
    if (q.status == 0 && q.out.find_first_not_of(" \n") == std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  return false;
}

void measure(const std::string& dir, const Strings& args) {
  Strings a{"measure", "--preset", "small"};
  a.insert(a.end(), args.begin(), args.end());
  auto r = test::run_facet(a, dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
}

/// Four materials (sorted: bad, gold, plastic, white); bad.bsdf is not a BSDF file.
void write_materials(const std::string& dir) {
  fs::create_directories(dir + "/mats");
  test::write_bytes(dir + "/mats/bad.bsdf", "this is not a tensor file\n");
  measure(dir, {"--model", "ggx_conductor", "--param", "alpha=0.3", "-o", "mats/gold.bsdf"});
  measure(dir, {"--model", "plastic", "--rgb", "-o", "mats/plastic.bsdf"});
  measure(dir, {"--model", "lambertian", "--isotropic", "-o", "mats/white.bsdf"});
}

void write_scene(const std::string& path) {
  std::ofstream(path) << R"({
  "camera": {"position": [0, 0.4, 3], "look_at": [0, 0, 0], "fov": 40},
  "film": {"width": 16, "height": 16, "exposure": 1},
  "integrator": {"spp": 4, "max_depth": 3, "seed": 7},
  "materials": {"m": {"type": "diffuse", "reflectance": [0.6, 0.5, 0.3]}},
  "shapes": [{"type": "sphere", "radius": 0.8, "material": "m"}],
  "environment": {"type": "studio"}
})";
}

void check_fit_summary(const std::string& plan, size_t done) {
  auto rows = test::read_summary_csv(plan + "/summary/summary.csv");
  REQUIRE(rows.size() == 4);
  CHECK(rows[0]["material"] == "bad");
  CHECK(rows[0]["state"] == (done == 4 ? "done" : "failed"));
  for (size_t i = 1; i < 4; ++i) {
    INFO(rows[i]["material"]);
    CHECK(rows[i]["state"] == "done");
    CHECK(std::stod(rows[i]["ratio"]) > 1);
    CHECK(std::stod(rows[i]["nrmse_cos"]) > 0);
    CHECK(fs::exists(rows[i]["fbrdf"]));
  }
  CHECK(fs::file_size(plan + "/summary/summary.png") > 0);
  CHECK_THAT(read_text(plan + "/summary/summary.md"), Contains(std::to_string(done) + " of 4 fits done"));
}

}  // namespace

TEST_CASE("facet batch on a single-node SLURM cluster: a fit array with its summary, a 4-part render with its merge",
          "[slurm]") {
  const std::string dir = test::scratch_dir("batch_slurm");
  Cluster c(dir + "/cluster", dir);
  INFO(c.start_log);
  REQUIRE(c.up);
  write_materials(dir);
  write_scene(dir + "/scene.json");

  // Fits: the array and the summary after it (afterany).
  REQUIRE(test::run_facet({"batch", "fit", "mats", "-o", "fits", "--preset", "tiny", "--cpus-per-task", "1"}, dir).status == 0);
  const std::string fits = dir + "/fits";
  Shell sub = shell(c.env() + "'" + fits + "/submit.sh'", dir);
  INFO(sub.out);
  REQUIRE(sub.status == 0);
  CHECK_THAT(sub.out, Contains("submitted job array") && Contains("--dependency=afterany:"));
  // The render: 4 parts and the merge after them (afterok).
  REQUIRE(test::run_facet({"batch", "render", "scene.json", "--parts", "4", "--spp", "12", "-o", "render",
                           "--cpus-per-task", "1", "--mem", "512", "--time", "5"},
                          dir).status == 0);
  const std::string render = dir + "/render";
  Shell rsub = shell(c.env() + "'" + render + "/submit.sh'", dir);
  INFO(rsub.out);
  REQUIRE(rsub.status == 0);
  CHECK_THAT(rsub.out, Contains("--dependency=afterok:"));
  // Re-submitting while the array is queued or running is refused (it would run tasks twice).
  Shell early = shell(c.env() + "'" + fits + "/submit.sh' --missing", dir);
  CHECK(early.status == 1);
  CHECK_THAT(early.out, Contains("still queued or running"));

  REQUIRE(wait_for_jobs(c, fits, 240, dir));
  // The broken material's task failed and is named with its log; the summary job ran after
  // the array, tabulated the three others and failed naming it.
  auto st = test::run_facet({"batch", "status", "fits"}, dir);
  CHECK(st.status == 1);
  CHECK_THAT(st.out, Contains("task 0 bad: FAILED\n  log: " + fits + "/logs/task-0.log") && Contains("bad.bsdf"));
  CHECK_THAT(read_text(fits + "/logs/task-0.log"), Contains("bad.bsdf"));
  const std::string summary_log = read_text(fits + "/logs/summary.log");
  CHECK_THAT(summary_log, Contains("1 of 4 fits") && Contains("task 0 bad") && Contains(fits + "/logs/task-0.log"));
  check_fit_summary(fits, 3);

  // Fix the file and re-submit only what is missing: one array task, index 0.
  measure(dir, {"--model", "beckmann_conductor", "--param", "metal=copper", "--param", "alpha=0.25", "-o", "mats/bad.bsdf"});
  Shell again = shell(c.env() + "'" + fits + "/submit.sh' --missing", dir);
  INFO(again.out);
  REQUIRE(again.status == 0);
  CHECK_THAT(again.out, Contains("tasks.sbatch --array=0)"));
  REQUIRE(wait_for_jobs(c, fits, 120, dir));
  CHECK(test::run_facet({"batch", "status", "fits"}, dir).status == 0);
  CHECK_THAT(read_text(fits + "/logs/summary.log"), Contains("4 of 4 fits"));
  check_fit_summary(fits, 4);
  for (int i = 1; i < 4; ++i)  // the three done fits were not run again
    CHECK_THAT(read_text(fits + "/logs/task-" + std::to_string(i) + ".log"), Contains("fitted "));

  // The render: every part done, merged by the dependent job, equal to one render.
  REQUIRE(wait_for_jobs(c, render, 240, dir));
  INFO(read_text(render + "/logs/merge.log"));
  REQUIRE(fs::exists(render + "/merged/merged.exr"));
  CHECK_THAT(read_text(render + "/logs/merge.log"), Contains("merged 4 parts: 16×16, 12 spp (samples 0-12)"));
  REQUIRE(test::run_facet({"render", "scene.json", "--spp", "12", "-o", "single"}, dir).status == 0);
  test::check_merge_matches_single(render, 4, dir + "/single.exr", 12);
}

TEST_CASE("facet batch through GNU parallel: the same fit plan and 4-part render with run-local.sh", "[slurm]") {
  const std::string dir = test::scratch_dir("batch_parallel");
  REQUIRE(shell("command -v parallel", dir).status == 0);  // scripts/slurm-cluster.sh start installs it
  write_materials(dir);
  write_scene(dir + "/scene.json");
  REQUIRE(test::run_facet({"batch", "fit", "mats", "-o", "fits", "--preset", "tiny", "--jobs", "2", "--emit", "list"}, dir).status == 0);
  const std::string fits = dir + "/fits";
  CHECK(!fs::exists(fits + "/tasks.sbatch"));
  Shell run = shell("'" + fits + "/run-local.sh'", dir);
  CHECK(run.status == 1);  // the broken file: named, and the summary not run
  CHECK_THAT(run.out, Contains("task 0 bad: FAILED") && Contains(fits + "/logs/task-0.log"));
  CHECK(!fs::exists(fits + "/summary/summary.csv"));
  measure(dir, {"--model", "beckmann_conductor", "--param", "metal=copper", "--param", "alpha=0.25", "-o", "mats/bad.bsdf"});
  run = shell("'" + fits + "/run-local.sh' --missing", dir);
  INFO(run.out);
  REQUIRE(run.status == 0);
  CHECK_THAT(run.out, Contains("4 of 4 fits"));
  check_fit_summary(fits, 4);
  // Only task 0 ran again: parallel's job log of the second run has one job.
  size_t jobs = 0;
  std::stringstream log(read_text(fits + "/logs/parallel.joblog"));
  for (std::string l; std::getline(log, l);) jobs += l.rfind("Seq", 0) != 0 && !l.empty();
  CHECK(jobs == 1);

  REQUIRE(test::run_facet({"batch", "render", "scene.json", "--parts", "4", "--spp", "12", "-o", "render", "--emit", "list"},
                          dir).status == 0);
  run = shell("'" + dir + "/render/run-local.sh'", dir);
  INFO(run.out);
  REQUIRE(run.status == 0);
  REQUIRE(test::run_facet({"render", "scene.json", "--spp", "12", "-o", "single"}, dir).status == 0);
  test::check_merge_matches_single(dir + "/render", 4, dir + "/single.exr", 12);
}
