// `facet batch` through the executable, running the plans' own command lines (jobs.txt) here:
// the plan's scripts (array range, --mem and --time from the cost model, the dependent final
// step), a failed task named with its error and log, a killed one named with its log's last
// line, re-running only the missing tasks, the cache skipping a done fit, the summary table,
// a 4-part render whose merge refuses a missing part and otherwise equals one render, and a
// folder's hidden files and interrupted writes' temporaries skipped (and counted), not planned;
// submit.sh --missing keeps the array's throttle; paths with spaces, % and quotes in the scripts;
// a material edited after its fit, or a changed preset, is to do again; the summary's plot the
// same size at 10 and at 1000 materials.
// tests/batch/ runs the same plans through a real SLURM cluster and GNU parallel.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "analysis/batch/batch_plan.h"
#include "analysis/batch/batch_run.h"
#include "brdf/util/error.h"
#include "compress/presets.h"
#include "compress/report.h"
#include "app/facet_cli.h"
#include "brdf/util/atomic_file.h"
#include "batch/batch_checks.h"
#include "support/test_paths.h"

using namespace facet;
using Catch::Contains;
using Strings = std::vector<std::string>;
namespace fs = std::filesystem;
using test::read_text;

namespace {

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  std::string l;
  while (std::getline(s, l))
    if (!l.empty()) out.push_back(l);
  return out;
}

/// Run one jobs.txt line with the shell, as GNU parallel does; its exit status.
int run_line(const std::string& line) {
  int rc = std::system(line.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

void measure(const std::string& dir, const Strings& args) {
  Strings a{"measure", "--preset", "small"};
  a.insert(a.end(), args.begin(), args.end());
  auto r = test::run_facet(a, dir);
  INFO(r.err);
  REQUIRE(r.status == 0);
}

}  // namespace

TEST_CASE("facet batch fit: a plan, a failed and a killed task named with their logs, re-running only those, the summary",
          "[app]") {
  const std::string dir = test::scratch_dir("cli_batch_fit");
  fs::create_directories(dir + "/mats");
  test::write_bytes(dir + "/mats/bad.bsdf", "this is not a tensor file\n");
  measure(dir, {"--model", "ggx_conductor", "--param", "alpha=0.3", "-o", "mats/gold.bsdf"});
  measure(dir, {"--model", "plastic", "--rgb", "-o", "mats/plastic.bsdf"});
  auto plan = test::run_facet({"batch", "fit", "mats", "-o", "plan", "--preset", "tiny", "--jobs", "2"}, dir);
  INFO(plan.err);
  REQUIRE(plan.status == 0);
  CHECK_THAT(plan.out, Contains("planned 3 fits") && Contains("submit.sh") && Contains("run-local.sh"));
  const std::string p = dir + "/plan";

  // The array and its requests: the cost model's for the largest input, tiny preset.
  analysis::TaskRequest req = analysis::fit_request("tiny", fs::file_size(dir + "/mats/gold.bsdf"));
  const std::string sb = read_text(p + "/tasks.sbatch");
  CHECK_THAT(sb, Contains("#SBATCH --array=0-2%2\n") && Contains("#SBATCH --cpus-per-task=2\n") &&
                     Contains("#SBATCH --mem=" + std::to_string(req.mem_mb) + "M\n") &&
                     Contains("#SBATCH --time=" + std::to_string(req.minutes) + "\n") &&
                     Contains("#SBATCH --output=\"" + p + "/logs/task-%a.log\"") &&
                     Contains("batch task '" + p + "' \"$SLURM_ARRAY_TASK_ID\""));
  CHECK_THAT(read_text(p + "/final.sbatch"), Contains("batch summary '" + p + "'"));
  CHECK_THAT(read_text(p + "/submit.sh"), Contains("--dependency=afterany:\"$aid\"") && Contains("--missing-indices"));
  const auto jobs = lines(read_text(p + "/jobs.txt"));
  REQUIRE(jobs.size() == 3);  // sorted: bad, gold, plastic

  // Run every task; the bad file's fails.
  CHECK(run_line(jobs[0]) == 1);
  CHECK(run_line(jobs[1]) == 0);
  CHECK(run_line(jobs[2]) == 0);
  CHECK_THAT(read_text(p + "/logs/task-0.log"), Contains("bad.bsdf"));
  CHECK(fs::exists(p + "/results/0.failed"));
  CHECK(!fs::exists(p + "/results/0.json"));

  // A killed task: a log, no result (what SLURM leaves after a time limit).
  fs::remove(p + "/results/2.json");
  std::ofstream(p + "/logs/task-2.log", std::ios::app) << "slurmstepd: error: *** JOB 7 ON vm CANCELLED DUE TO TIME LIMIT ***\n";

  auto st = test::run_facet({"batch", "status", "plan"}, dir);
  CHECK(st.status == 1);
  CHECK_THAT(st.out, Contains("task 0 bad: FAILED\n  log: " + p + "/logs/task-0.log\n") && Contains("bad.bsdf"));
  CHECK_THAT(st.out, Contains("task 2 plastic: no result") && Contains("CANCELLED DUE TO TIME LIMIT"));
  CHECK_THAT(st.out, Contains("1 of 3 tasks done") && Contains("submit.sh --missing"));
  CHECK_THAT(st.out, !Contains("task 1 gold"));
  CHECK(test::run_facet({"batch", "status", "plan", "--missing-indices"}, dir).out == "0,2\n");

  // The summary of what is there, the others named; it fails so that the scheduler marks it.
  auto sum = test::run_facet({"batch", "summary", "plan"}, dir);
  CHECK(sum.status == 1);
  CHECK_THAT(sum.err, Contains("2 of 3 fits") && Contains("task 0 bad") && Contains(p + "/logs/task-0.log") &&
                          Contains("task 2 plastic"));
  auto rows = test::read_summary_csv(p + "/summary/summary.csv");
  REQUIRE(rows.size() == 3);
  CHECK(rows[0]["state"] == "failed");
  CHECK(rows[1]["state"] == "done");
  CHECK(rows[2]["state"] == "missing");
  CHECK(fs::exists(p + "/summary/summary.png"));

  // Fix the file; re-run exactly the missing tasks.
  measure(dir, {"--model", "lambertian", "--isotropic", "-o", "mats/bad.bsdf"});
  auto missing = lines(test::run_facet({"batch", "status", "plan", "--missing-commands"}, dir).out);
  CHECK(missing == Strings{jobs[0], jobs[2]});
  const auto gold_fit = fs::last_write_time(fs::path(rows[1]["fbrdf"]));
  for (const auto& l : missing) CHECK(run_line(l) == 0);
  CHECK_THAT(read_text(p + "/logs/task-2.log"), Contains("reused plastic"));  // its fit was cached
  CHECK(test::run_facet({"batch", "status", "plan"}, dir).status == 0);
  CHECK(run_line(jobs[1]) == 0);  // a done task again: read back from the cache, not refitted
  CHECK_THAT(read_text(p + "/logs/task-1.log"), Contains("reused gold"));
  CHECK(fs::last_write_time(fs::path(rows[1]["fbrdf"])) == gold_fit);

  sum = test::run_facet({"batch", "summary", "plan"}, dir);
  INFO(sum.err);
  REQUIRE(sum.status == 0);
  rows = test::read_summary_csv(p + "/summary/summary.csv");
  REQUIRE(rows.size() == 3);
  for (auto& r : rows) {
    INFO(r["material"]);
    CHECK(r["state"] == "done");
    CHECK(std::stod(r["ratio"]) > 1);  // a fit smaller than its input
    CHECK(std::stod(r["output_bytes"]) < std::stod(r["input_bytes"]));
    CHECK(std::stod(r["nrmse_cos"]) > 0);
  }
  CHECK(rows[0]["material"] == "bad");
  CHECK(rows[2]["reused"] == "yes");
  const std::string md = read_text(p + "/summary/summary.md");
  CHECK_THAT(md, Contains("| gold | done |") && Contains("3 of 3 fits done"));
  CHECK(fs::file_size(p + "/summary/summary.png") > 0);
}

TEST_CASE("facet batch render: 4 parts, a missing part refused by the merge, then the image of one render", "[app]") {
  const std::string dir = test::scratch_dir("cli_batch_render");
  std::ofstream(dir + "/scene.json") << R"({
  "camera": {"position": [0, 0.4, 3], "look_at": [0, 0, 0], "fov": 40},
  "film": {"width": 12, "height": 12, "exposure": 1},
  "integrator": {"spp": 4, "max_depth": 3, "seed": 5},
  "materials": {"m": {"type": "diffuse", "reflectance": [0.6, 0.5, 0.3]}},
  "shapes": [{"type": "sphere", "radius": 0.8, "material": "m"}],
  "environment": {"type": "studio"}
})";
  auto plan = test::run_facet({"batch", "render", "scene.json", "--parts", "4", "--spp", "10", "-o", "plan"}, dir);
  INFO(plan.err);
  REQUIRE(plan.status == 0);
  const std::string p = dir + "/plan";
  CHECK_THAT(read_text(p + "/tasks.sbatch"), Contains("#SBATCH --array=0-3\n"));
  CHECK_THAT(read_text(p + "/submit.sh"), Contains("--dependency=afterok:\"$aid\""));
  CHECK_THAT(read_text(p + "/final.sbatch"), Contains("batch merge '" + p + "'"));
  const auto jobs = lines(read_text(p + "/jobs.txt"));
  REQUIRE(jobs.size() == 4);
  for (int i = 0; i < 3; ++i) CHECK(run_line(jobs[i]) == 0);
  // Samples 10 = 3 + 3 + 2 + 2, in order.
  render::ImageMetadata m2;
  render::read_image(p + "/parts/part-2.exr", &m2);
  CHECK(m2["facet:sample_ranges"] == "6-8");

  const Strings before = test::folder_entries(p);
  auto merge = test::run_facet({"batch", "merge", "plan"}, dir);
  CHECK(merge.status == 1);
  CHECK_THAT(merge.err, Contains("1 of 4 parts") && Contains("part 3 (samples 8-10): not run") &&
                            Contains("nothing merged"));
  CHECK(test::folder_entries(p) == before);  // no merged.exr, merged.png or temporary

  CHECK(run_line(jobs[3]) == 0);
  CHECK(run_line(jobs[3]) == 0);  // a done part is not rendered again
  CHECK_THAT(read_text(p + "/logs/task-3.log"), Contains("already done"));
  merge = test::run_facet({"batch", "merge", "plan"}, dir);
  INFO(merge.err);
  REQUIRE(merge.status == 0);
  CHECK_THAT(merge.out, Contains("merged 4 parts: 12×12, 10 spp (samples 0-10)"));
  auto single = test::run_facet({"render", "scene.json", "--spp", "10", "-o", "single"}, dir);
  REQUIRE(single.status == 0);
  test::check_merge_matches_single(p, 4, dir + "/single.exr", 10);
}

TEST_CASE("facet batch: bad inputs fail naming the file and what was wrong", "[app]") {
  const std::string dir = test::scratch_dir("cli_batch_bad");
  fs::create_directories(dir + "/empty");
  std::ofstream(dir + "/list.txt") << "# materials\n\nnone.bsdf\n";
  std::ofstream(dir + "/scene.json") << R"({
  "camera": {"position": [0, 0, 3], "look_at": [0, 0, 0], "fov": 40},
  "film": {"width": 4, "height": 4},
  "integrator": {"spp": 2},
  "materials": {"m": {"type": "diffuse", "reflectance": [0.5, 0.5, 0.5]}},
  "shapes": [{"type": "sphere", "radius": 0.8, "material": "m"}]
})";
  struct Case {
    const char* what;
    Strings args, expect;
  };
  const Case cases[] = {
      {"a folder without materials", {"batch", "fit", "empty", "-o", "p"}, {"empty", "no material files"}},
      {"a list naming a missing file", {"batch", "fit", "list.txt", "-o", "p"}, {"list.txt:3", "none.bsdf", "no such file"}},
      {"a missing input", {"batch", "fit", "gone", "-o", "p"}, {"gone", "no such file or folder"}},
      {"an unknown preset", {"batch", "fit", "list.txt", "-o", "p", "--preset", "huge"}, {"huge"}},
      {"more parts than samples", {"batch", "render", "scene.json", "--parts", "3", "--spp", "2", "-o", "p"},
       {"--parts 3", "more parts than samples"}},
      {"a folder that is not a plan", {"batch", "status", "empty"}, {"empty/plan.json", "not a facet batch folder"}},
      {"--emit of something else", {"batch", "render", "scene.json", "--parts", "1", "-o", "p", "--emit", "pbs"}, {"--emit pbs"}},
  };
  for (const Case& c : cases) {
    auto r = test::run_facet(c.args, dir);
    INFO(c.what << ": " << r.err);
    CHECK(r.status != 0);
    for (const auto& e : c.expect) CHECK_THAT(r.err, Contains(e));
    CHECK(!fs::exists(dir + "/p"));
  }
  // A task index past the plan's, and another plan into the same folder.
  REQUIRE(test::run_facet({"batch", "render", "scene.json", "--parts", "2", "-o", "r"}, dir).status == 0);
  auto t = test::run_facet({"batch", "task", "r", "2"}, dir);
  CHECK(t.status == 1);
  CHECK_THAT(t.err, Contains("no task 2") && Contains("0 to 1"));
  auto again = test::run_facet({"batch", "render", "scene.json", "--parts", "1", "-o", "r"}, dir);
  CHECK(again.status == 1);
  CHECK_THAT(again.err, Contains("holds another plan"));
  CHECK(test::run_facet({"batch", "render", "scene.json", "--parts", "2", "-o", "r"}, dir).status == 0);  // the same plan
}

TEST_CASE("facet batch fit: the atomic writer's temporaries and hidden files in a folder are skipped, and counted", "[app]") {
  const std::string dir = test::scratch_dir("cli_batch_hidden");
  fs::create_directories(dir + "/mats");
  measure(dir, {"--model", "lambertian", "-o", "mats/white.bsdf"});
  // A leftover of an interrupted write (the name temp_sibling gives) and a hidden file.
  const std::string temp = fs::path(temp_sibling(dir + "/mats/white.bsdf")).filename().string();
  CHECK(is_temp_sibling_name(temp));
  CHECK(is_temp_sibling_name(".a.b.tmp123-45.bsdf"));
  CHECK_FALSE(is_temp_sibling_name("a.tmp123-45.bsdf"));
  CHECK_FALSE(is_temp_sibling_name(".a.tmp12x-4.bsdf"));
  fs::copy_file(dir + "/mats/white.bsdf", dir + "/mats/" + temp);
  fs::copy_file(dir + "/mats/white.bsdf", dir + "/mats/.old.bsdf");
  auto plan = test::run_facet({"batch", "fit", "mats", "-o", "plan", "--preset", "tiny"}, dir);
  INFO(plan.out << plan.err);
  REQUIRE(plan.status == 0);
  CHECK_THAT(plan.out, Contains("planned 1 fits") &&
                           Contains("skipped 2 hidden files (1 a temporary of an interrupted write)") &&
                           Contains(temp) && Contains(".old.bsdf"));
  CHECK(analysis::read_plan(dir + "/plan").fits.size() == 1);
  // A folder of hidden files only: none to plan, and the message says why.
  fs::create_directories(dir + "/only");
  fs::copy_file(dir + "/mats/white.bsdf", dir + "/only/.x.bsdf");
  auto none = test::run_facet({"batch", "fit", "only", "-o", "p2"}, dir);
  CHECK(none.status == 1);
  CHECK_THAT(none.err, Contains("no material files") && Contains("1 hidden ones skipped"));
}

TEST_CASE("facet batch: submit.sh --missing keeps the array's %N throttle", "[app]") {
  const std::string dir = test::scratch_dir("cli_batch_throttle");
  std::ofstream(dir + "/scene.json") << R"({
  "camera": {"position": [0, 0, 3], "look_at": [0, 0, 0], "fov": 40},
  "film": {"width": 4, "height": 4},
  "integrator": {"spp": 3},
  "materials": {"m": {"type": "diffuse", "reflectance": [0.5, 0.5, 0.5]}},
  "shapes": [{"type": "sphere", "radius": 0.8, "material": "m"}]
})";
  REQUIRE(test::run_facet({"batch", "render", "scene.json", "--parts", "3", "-o", "plan", "--jobs", "2"}, dir).status == 0);
  CHECK_THAT(read_text(dir + "/plan/tasks.sbatch"), Contains("#SBATCH --array=0-2%2\n"));
  // A stand-in sbatch that records its arguments (and a squeue that sees nothing queued).
  fs::create_directories(dir + "/bin");
  std::ofstream(dir + "/bin/sbatch") << "#!/bin/sh\necho \"$@\" >> '" << dir << "/sbatch.args'\necho 17\n";
  std::ofstream(dir + "/bin/squeue") << "#!/bin/sh\nexit 0\n";
  for (const char* f : {"/bin/sbatch", "/bin/squeue"})
    fs::permissions(dir + f, fs::perms::owner_all, fs::perm_options::add);
  const std::string cmd = "cd '" + dir + "' && PATH='" + dir + "/bin':\"$PATH\" ./plan/submit.sh --missing > submit.out 2>&1";
  CHECK(run_line(cmd) == 0);
  INFO(read_text(dir + "/submit.out"));
  const auto calls = lines(read_text(dir + "/sbatch.args"));
  REQUIRE(calls.size() == 2);  // the array, then the merge
  CHECK_THAT(calls[0], Contains("--array=0,1,2%2 ") && Contains("tasks.sbatch"));
  CHECK_THAT(calls[1], Contains("--dependency=afterok:17") && Contains("final.sbatch"));
}

namespace {
/// An #SBATCH line's value as sbatch reads it (quotes group, a backslash escapes the next
/// character), then as a SLURM filename pattern for array task `task` ("%%" is '%', "%a" the
/// task index).
std::string slurm_output(const std::string& script, int task) {
  const std::string key = "#SBATCH --output=";
  size_t at = script.find(key);
  if (at == std::string::npos) return "(no --output line)";
  std::string arg;
  char q = 0;
  for (size_t i = at + key.size(); i < script.size() && script[i] != '\n'; ++i) {
    char c = script[i];
    if (c == '\\' && i + 1 < script.size()) arg += script[++i];
    else if (q && c == q) q = 0;
    else if (!q && (c == '"' || c == '\'')) q = c;
    else if (!q && (c == ' ' || c == '#')) break;
    else arg += c;
  }
  std::string out;
  for (size_t i = 0; i < arg.size(); ++i) {
    if (arg[i] == '%' && i + 1 < arg.size() && arg[i + 1] == '%') out += '%', ++i;
    else if (arg[i] == '%' && i + 1 < arg.size() && arg[i + 1] == 'a') out += std::to_string(task), ++i;
    else out += arg[i];
  }
  return out;
}
}  // namespace

TEST_CASE("facet batch: paths with spaces, % and quotes are quoted and escaped in every script", "[app]") {
  const std::string dir = test::scratch_dir("cli_batch_quoting");
  const std::string mats = "mats %x 'q'", plan = "plan dir %x 'q'";
  fs::create_directories(dir + "/" + mats);
  measure(dir, {"--model", "lambertian", "-o", mats + "/white.bsdf"});
  auto r = test::run_facet({"batch", "fit", mats, "-o", plan, "--preset", "tiny"}, dir);
  INFO(r.out << r.err);
  REQUIRE(r.status == 0);
  const std::string p = dir + "/" + plan;
  // SLURM reads the log paths as they are: quoted (the space), '%' doubled (not the job name).
  const std::string tasks = read_text(p + "/tasks.sbatch");
  CHECK_THAT(tasks, Contains("#SBATCH --output=\"" + dir + "/plan dir %%x 'q'/logs/task-%a.log\"\n"));
  CHECK(slurm_output(tasks, 3) == p + "/logs/task-3.log");
  CHECK(slurm_output(read_text(p + "/final.sbatch"), 0) == p + "/logs/summary.log");
  // The shell scripts run as they are, here through GNU parallel (installed with the build's
  // dependencies; tests/batch/ runs the same through SLURM).
  if (std::system("parallel --version 2>/dev/null | grep -q 'GNU parallel'") != 0) {
    WARN("GNU parallel not installed: run-local.sh not run");
    return;
  }
  CHECK(run_line("cd '" + dir + "' && ./\"" + plan + "\"/run-local.sh > run.out 2>&1") == 0);
  INFO(read_text(dir + "/run.out"));
  CHECK(fs::exists(p + "/results/0.json"));
  CHECK(fs::exists(p + "/logs/task-0.log"));
  auto rows = test::read_summary_csv(p + "/summary/summary.csv");
  REQUIRE(rows.size() == 1);
  CHECK(rows[0]["state"] == "done");
  // --missing: nothing left to do, the same quoting.
  CHECK(run_line("cd '" + dir + "' && ./\"" + plan + "\"/run-local.sh --missing > run2.out 2>&1") == 0);
}

TEST_CASE("facet batch: a material edited after its fit, or a changed preset, is stale: to do again", "[app]") {
  const std::string dir = test::scratch_dir("cli_batch_stale");
  fs::create_directories(dir + "/mats");
  measure(dir, {"--model", "lambertian", "-o", "mats/white.bsdf"});
  REQUIRE(test::run_facet({"batch", "fit", "mats", "-o", "plan", "--preset", "tiny"}, dir).status == 0);
  const std::string p = dir + "/plan";
  const auto jobs = lines(read_text(p + "/jobs.txt"));
  REQUIRE(jobs.size() == 1);
  REQUIRE(run_line(jobs[0]) == 0);
  CHECK(test::run_facet({"batch", "status", "plan"}, dir).status == 0);
  // Touched (a new mtime, the same bytes): the content hash says it is the same file.
  const std::string bytes = read_text(dir + "/mats/white.bsdf");
  fs::last_write_time(dir + "/mats/white.bsdf", fs::last_write_time(dir + "/mats/white.bsdf") + std::chrono::seconds(5));
  CHECK(test::run_facet({"batch", "status", "plan"}, dir).status == 0);

  // Edited: stale, named with why, and re-run by --missing.
  measure(dir, {"--model", "lambertian", "--param", "albedo=0.3", "-o", "mats/white.bsdf"});
  REQUIRE(read_text(dir + "/mats/white.bsdf") != bytes);
  auto st = test::run_facet({"batch", "status", "plan"}, dir);
  INFO(st.out);
  CHECK(st.status == 1);
  CHECK_THAT(st.out, Contains("task 0 white: stale") && Contains("white.bsdf changed since its fit"));
  CHECK(test::run_facet({"batch", "status", "plan", "--missing-indices"}, dir).out == "0\n");
  CHECK(lines(test::run_facet({"batch", "status", "plan", "--missing-commands"}, dir).out) == jobs);
  auto sum = test::run_facet({"batch", "summary", "plan"}, dir);
  CHECK(sum.status == 1);
  CHECK(test::read_summary_csv(p + "/summary/summary.csv").at(0)["state"] == "stale");
  REQUIRE(run_line(jobs[0]) == 0);
  CHECK_THAT(read_text(p + "/logs/task-0.log"), Contains("fitted white"));  // the new content: a new fit
  CHECK(test::run_facet({"batch", "status", "plan"}, dir).status == 0);

  // A result fitted under another preset fingerprint (the preset's contents or the fitter changed).
  std::string result = read_text(p + "/results/0.json");
  const std::string key = "\"preset_fingerprint\":";
  size_t at = result.find(key);
  REQUIRE(at != std::string::npos);
  result.insert(result.find('"', at + key.size()) + 1, "older ");
  test::write_bytes(p + "/results/0.json", result);
  st = test::run_facet({"batch", "status", "plan"}, dir);
  CHECK(st.status == 1);
  CHECK_THAT(st.out, Contains("stale") && Contains("the preset 'tiny' changed since the fit"));
}

namespace {
/// A PNG's width and height (its IHDR chunk).
std::pair<int, int> png_size(const std::string& path) {
  const std::string b = read_text(path);
  if (b.size() < 24) return {0, 0};
  auto be32 = [&](size_t at) {
    return int((unsigned char)b[at]) << 24 | int((unsigned char)b[at + 1]) << 16 | int((unsigned char)b[at + 2]) << 8 |
           int((unsigned char)b[at + 3]);
  };
  return {be32(16), be32(20)};
}

/// A plan of `n` materials, each with a result as a task writes it (the fit's summary made up:
/// material k's error rises with k), so that the summary is made without fitting.
analysis::BatchPlan made_up_results(const std::string& dir, size_t n) {
  fs::create_directories(dir + "/mats");
  std::vector<std::string> inputs;
  for (size_t k = 0; k < n; ++k) {
    inputs.push_back(str(dir, "/mats/m", k, ".bsdf"));
    test::write_bytes(inputs.back(), std::string(100 + k, 'x'));
  }
  analysis::FitPlanOptions o;
  o.preset = "tiny";
  analysis::BatchPlan p = analysis::make_fit_plan(inputs, dir + "/plan", test::facet_executable(), o);
  analysis::write_plan(p, false, true);
  for (size_t k = 0; k < n; ++k) {
    compress::FitSummary s;
    s.input_bytes = 100000 + 37 * k;
    s.output_bytes = 2000 + 13 * ((k * 7919) % n);
    s.ratio = double(s.input_bytes) / double(s.output_bytes);
    s.overall.nrmse = 0.01 + 0.1 * double(k) / double(n);
    const auto mtime = fs::last_write_time(inputs[k]);
    nlohmann::json rec = {{"index", k}, {"name", p.fits[k].name}, {"input", inputs[k]}, {"cache", inputs[k]},
                          {"reused", false}, {"report", s.to_json()}, {"seconds", 1.0}, {"line", "made up"},
                          {"input_file", {{"bytes", fs::file_size(inputs[k])},
                                          {"mtime_ns", int64_t(mtime.time_since_epoch().count())},
                                          {"fnv1a64", "0"}}},
                          {"preset_fingerprint", compress::preset_fingerprint(compress::make_preset("tiny"))}};
    test::write_bytes(p.result_path(k), rec.dump());
  }
  return p;
}
}  // namespace

TEST_CASE("facet batch summary: a plot that reads at 10 and at 1000 materials, its table in the summary", "[app]") {
  for (size_t n : {size_t(10), size_t(1000)}) {
    INFO(n << " materials");
    const std::string dir = test::scratch_dir(str("cli_batch_plot_", n));
    analysis::BatchPlan p = made_up_results(dir, n);
    analysis::SummaryFiles f = analysis::write_fit_summary(p);
    CHECK(f.done == n);
    // The same size whatever the count (a bar per material made it 40 px wider per material).
    CHECK(png_size(f.png) == std::pair<int, int>{1400, 600});
    // The plot's data: one point per material, the worst few named, the distribution.
    CHECK(lines(read_text(dir + "/plan/summary/summary.dat")).size() == n + 1);
    CHECK(lines(read_text(dir + "/plan/summary/summary_worst.dat")).size() == 6);
    CHECK_THAT(read_text(dir + "/plan/summary/summary_worst.dat"), Contains(str("\"m", n - 1, "\"")));
    const std::string md = read_text(f.md);
    CHECK_THAT(md, Contains("## Distribution (summary.png)") && Contains("| nrmse_cos | 0.01 |") &&
                       Contains(str("The worst fits by nrmse_cos:\n\n| material | nrmse_cos | ratio | output bytes |\n"
                                    "|---|---:|---:|---:|\n| m", n - 1, " | ")));
  }
}
