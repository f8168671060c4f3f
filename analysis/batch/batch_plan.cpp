// Planning `facet batch` (see batch_plan.h): the inputs, the cost model, plan.json and the
// scripts that SLURM, GNU parallel or a shell run.
#include "analysis/batch/batch_plan.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "brdf/measured_file.h"
#include "brdf/util/atomic_file.h"
#include "brdf/util/error.h"
#include "brdf/util/quoted.h"
#include "compress/presets.h"
#include "renderer/scene/scene_loader.h"

namespace facet::analysis {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// A single-quoted shell word ('it'\''s').
std::string sh(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

bool is_material_file(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e == ".bsdf" || e == ".binary";
}

std::string absolute(const std::string& p) { return fs::weakly_canonical(fs::absolute(p)).string(); }

const char* kind_name(BatchKind k) { return k == BatchKind::Fit ? "fit" : "render"; }

}  // namespace

std::string BatchPlan::task_name(size_t i) const {
  return kind == BatchKind::Fit ? fits.at(i).name : str("part-", i);
}
std::string BatchPlan::log_path(size_t i) const { return str(dir, "/logs/task-", i, ".log"); }
std::string BatchPlan::final_log_path() const {
  return dir + (kind == BatchKind::Fit ? "/logs/summary.log" : "/logs/merge.log");
}
std::string BatchPlan::result_path(size_t i) const { return str(dir, "/results/", i, ".json"); }
std::string BatchPlan::failure_path(size_t i) const { return str(dir, "/results/", i, ".failed"); }
std::string BatchPlan::part_stem(size_t i) const { return str(dir, "/parts/part-", i); }
std::string BatchPlan::task_command(size_t i) const {
  return str(sh(facet), " -q batch task ", sh(dir), " ", i, " > ", sh(log_path(i)), " 2>&1");
}

std::vector<std::string> collect_fit_inputs(const std::vector<std::string>& args, SkippedInputs* skipped) {
  std::vector<std::string> out;
  SkippedInputs skip;
  for (const std::string& a : args) {
    std::error_code ec;
    if (fs::is_directory(a, ec)) {
      std::vector<std::string> found;
      size_t hidden = 0;
      for (const auto& e : fs::directory_iterator(a, ec)) {
        if (!e.is_regular_file() || !is_material_file(e.path())) continue;
        const std::string name = e.path().filename().string();
        if (name[0] == '.') {  // hidden, or a temporary of an interrupted write: not an input
          skip.hidden.push_back(e.path().string());
          skip.temporaries += is_temp_sibling_name(name);
          ++hidden;
          continue;
        }
        found.push_back(absolute(e.path().string()));
      }
      if (ec) fail(a, ": cannot list the folder (", ec.message(), ")");
      if (found.empty())
        fail(a, ": the folder holds no material files (.bsdf, .binary)",
             hidden ? str("; ", hidden, " hidden ones skipped (names starting with '.')") : std::string());
      std::sort(found.begin(), found.end());
      out.insert(out.end(), found.begin(), found.end());
    } else if (!fs::exists(a, ec)) {
      fail(a, ": no such file or folder");
    } else if (is_material_file(a) || detect_measured_format(a) != MeasuredFormat::Unknown) {
      out.push_back(absolute(a));
    } else {
      // A list of files.
      std::ifstream in(a);
      if (!in) fail(a, ": cannot open the list");
      std::string line;
      int n = 0, listed = 0;
      while (std::getline(in, line)) {
        ++n;
        auto b = line.find_first_not_of(" \t\r"), e = line.find_last_not_of(" \t\r");
        if (b == std::string::npos || line[b] == '#') continue;
        std::string p = line.substr(b, e - b + 1);
        if (p.find('\0') != std::string::npos) fail(a, ":", n, ": not a text list of files");
        fs::path path = fs::path(p).is_absolute() ? fs::path(p) : fs::path(a).parent_path() / p;
        if (!fs::is_regular_file(path, ec)) fail(a, ":", n, ": ", path.string(), ": no such file");
        out.push_back(absolute(path.string()));
        ++listed;
      }
      if (listed == 0) fail(a, ": neither a material file (.bsdf, .binary) nor a list naming any");
    }
  }
  if (out.empty()) fail("facet batch fit: no material files given");
  std::sort(skip.hidden.begin(), skip.hidden.end());
  if (skipped) *skipped = skip;
  std::set<std::string> seen;
  for (const auto& p : out)
    if (!seen.insert(p).second) fail(p, ": listed twice (each file is fitted once)");
  return out;
}

std::string describe_skipped(const SkippedInputs& s) {
  if (s.hidden.empty()) return {};
  std::string names;
  for (size_t i = 0; i < s.hidden.size() && i < 5; ++i)
    names += (i ? ", " : "") + fs::path(s.hidden[i]).filename().string();
  if (s.hidden.size() > 5) names += str(", and ", s.hidden.size() - 5, " more");
  return str("skipped ", s.hidden.size(), " hidden file", s.hidden.size() == 1 ? "" : "s",
             s.temporaries ? str(" (", s.temporaries, s.temporaries == 1 ? " a temporary" : " temporaries",
                                 " of an interrupted write)")
                           : std::string(),
             ": ", names);
}

// The cost model of one fit, measured with `facet fit --threads 1` (/usr/bin/time, CPU seconds
// user+sys and peak RSS) on this project's 2-core machine, on `facet measure --preset small`
// files (0.08–0.65 MB, 3–8 bands) and the 111 MB `database` Morpho file (195 bands):
//   preset    small file        111 MB Morpho
//   tiny      1.1 s,  138 MB    12.7 s,  402 MB
//   default   4.0 s,  169 MB    90.6 s,  631 MB
// A fit's work grows with its bands and grid nodes, and a file's size with its bands and
// incidences; the file size is what a plan knows without reading every file, so the model is
// linear in it: seconds = s0 + s1·MB, memory = m0 + m1·MB, with (s0, m0) from the small files
// and (s1, m1) from the slope up to the Morpho file. `fine` and `paper` (not run on the Morpho
// file: they take minutes and GBs there) scale default's costs by their grids' node counts.
// The request asks for 3× the model's time (a slower or busier node, an other file's band
// count) and 1.5× its memory plus 256 MB, at least 5 minutes: an array task killed for its
// limits is re-submitted by `submit.sh --missing` with a larger --time / --mem.
namespace {
struct Cost {
  double s0, s1, m0, m1;  // s, s/MB, MB, MB/MB
};
Cost preset_cost(const std::string& preset) {
  const Cost tiny{1.1, 0.105, 138, 2.4};
  const Cost dflt{4.0, 0.78, 169, 4.2};
  if (preset == "tiny") return tiny;
  if (preset == "default") return dflt;
  // Scale default by the grid's node count (the fitter's work and tables are per node).
  double nodes_default = double(compress::make_preset("default").grid.size());
  double f = double(compress::make_preset(preset).grid.size()) / nodes_default;
  // Memory: the ~130 MB every facet process holds, plus default's per-node share scaled.
  return {dflt.s0 * f, dflt.s1 * f, 130 + (dflt.m0 - 130) * f, dflt.m1 * f};
}
}  // namespace

TaskRequest fit_request(const std::string& preset, uint64_t bytes) {
  Cost c = preset_cost(preset);
  double mb = double(bytes) / 1e6;
  TaskRequest r;
  r.minutes = std::max<int64_t>(5, int64_t(std::ceil(3 * (c.s0 + c.s1 * mb) / 60)));
  r.mem_mb = int64_t(std::ceil((1.5 * (c.m0 + c.m1 * mb) + 256) / 64) * 64);
  return r;
}

BatchPlan make_fit_plan(const std::vector<std::string>& inputs, const std::string& dir, const std::string& facet_exe,
                        const FitPlanOptions& o) {
  const auto names = compress::preset_names();
  if (std::find(names.begin(), names.end(), o.preset) == names.end()) fail("--preset ", o.preset, ": no such preset");
  BatchPlan p;
  p.kind = BatchKind::Fit;
  p.dir = absolute(dir);
  p.facet = absolute(facet_exe);
  p.preset = o.preset;
  p.max_parallel = o.sched.max_parallel;
  p.sbatch_args = o.sched.sbatch_args;
  std::map<std::string, int> stems;
  for (const auto& in : inputs) stems[fs::path(in).stem().string()]++;
  uint64_t largest = 0;
  for (size_t i = 0; i < inputs.size(); ++i) {
    FitTask t;
    t.input = inputs[i];
    t.name = fs::path(t.input).stem().string();
    if (stems[t.name] > 1) t.name += str("-", i);
    t.bytes = fs::file_size(t.input);
    largest = std::max(largest, t.bytes);
    p.fits.push_back(t);
  }
  p.task = fit_request(o.preset, largest);
  p.task.cpus = o.sched.cpus;
  if (o.sched.mem_mb > 0) p.task.mem_mb = o.sched.mem_mb;
  if (o.sched.minutes > 0) p.task.minutes = o.sched.minutes;
  p.final_step = {1, 1024, 10};
  return p;
}

std::vector<RenderPart> split_samples(int64_t spp, int parts) {
  if (parts < 1) fail("--parts ", parts, ": at least 1");
  if (spp < parts) fail("--parts ", parts, ": more parts than samples per pixel (", spp, ")");
  std::vector<RenderPart> out;
  int64_t first = 0;
  for (int i = 0; i < parts; ++i) {
    int64_t n = spp / parts + (i < spp % parts ? 1 : 0);
    out.push_back({first, n});
    first += n;
  }
  return out;
}

BatchPlan make_render_plan(const std::string& scene, const std::string& dir, const std::string& facet_exe,
                           const RenderPlanOptions& o) {
  // The scene is parsed now (a broken scene fails here, not in N array tasks); its
  // materials are loaded too, which a render needs anyway.
  render::SceneOptions so;
  so.check_output = false;
  so.check_memory = false;  // the parts are rendered on the cluster's nodes, not here
  if (o.spp > 0) so.spp = int(o.spp);
  render::Scene s = render::load_scene(scene, so);
  BatchPlan p;
  p.kind = BatchKind::Render;
  p.dir = absolute(dir);
  p.facet = absolute(facet_exe);
  p.scene = absolute(scene);
  p.spp = s.integrator.spp;
  p.parts = split_samples(p.spp, o.parts);
  p.task = {o.sched.cpus, o.sched.mem_mb, o.sched.minutes};
  p.final_step = {1, std::max<int64_t>(1024, o.sched.mem_mb), 30};
  p.max_parallel = o.sched.max_parallel;
  p.sbatch_args = o.sched.sbatch_args;
  return p;
}

namespace {

json to_json(const BatchPlan& p) {
  json j;
  j["facet_batch_plan"] = 1;
  j["kind"] = kind_name(p.kind);
  j["dir"] = p.dir;
  j["facet"] = p.facet;
  if (p.kind == BatchKind::Fit) {
    j["preset"] = p.preset;
    json t = json::array();
    for (const auto& f : p.fits) t.push_back({{"name", f.name}, {"input", f.input}, {"bytes", f.bytes}});
    j["fits"] = t;
  } else {
    j["scene"] = p.scene;
    j["spp"] = p.spp;
    json t = json::array();
    for (const auto& r : p.parts) t.push_back({{"first_sample", r.first_sample}, {"spp", r.spp}});
    j["parts"] = t;
  }
  auto req = [](const TaskRequest& r) { return json{{"cpus", r.cpus}, {"mem_mb", r.mem_mb}, {"minutes", r.minutes}}; };
  j["task_request"] = req(p.task);
  j["final_request"] = req(p.final_step);
  j["max_parallel"] = p.max_parallel;
  j["sbatch_args"] = p.sbatch_args;
  return j;
}

/// A path as a SLURM filename pattern: '%' doubled (SLURM reads %x, %j, %a... as patterns).
std::string slurm_literal(const std::string& path) {
  std::string out;
  for (char c : path) out += c == '%' ? std::string("%%") : std::string(1, c);
  return out;
}

/// A value of an #SBATCH line, as sbatch reads one: in double quotes (spaces and '#' kept), '"'
/// and '\\' escaped with a backslash.
std::string sbatch_quoted(const std::string& value) {
  std::string out = "\"";
  for (char c : value) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

/// `log` is a SLURM filename pattern (slurm_literal of the path, plus %a where wanted).
std::string sbatch_header(const BatchPlan& p, const std::string& job, const TaskRequest& r, const std::string& log) {
  std::string s = str("#SBATCH --job-name=", job, "\n#SBATCH --cpus-per-task=", r.cpus, "\n#SBATCH --mem=", r.mem_mb,
                      "M\n#SBATCH --time=", r.minutes, "\n#SBATCH --output=", sbatch_quoted(log), "\n");
  for (const auto& a : p.sbatch_args) s += "#SBATCH " + a + "\n";
  return s;
}

void write_script(const std::string& path, const std::string& text) {
  write_text_file_atomic(path, text);
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
}

// The scripts, as templates: @NAME@ is replaced by fill(). Every path in them is absolute and
// single-quoted; they hold no logic beyond what a scheduler user would write by hand.
const char* const kRunLocal = R"SH(#!/bin/bash
# facet batch: run the @WHAT@ of @PLAN_FILE@ on this machine
# through GNU parallel, then the @FINAL@ (only if every task succeeded).
# --missing: only the tasks without a result (facet batch status).
set -euo pipefail
jobs=@JOBS@
if [ "${1:-}" = --missing ]; then
  jobs=@MISSING_JOBS@
  @FACET@ batch status @PLAN@ --missing-commands > "$jobs"
fi
parallel --version 2>/dev/null | grep -q 'GNU parallel' || {
  echo "run-local.sh: needs GNU parallel (apt-get install parallel; moreutils' parallel is another tool)" >&2
  exit 1
}
parallel --will-cite -j @PARALLEL_JOBS@ --joblog @PARALLEL_LOG@ < "$jobs" || {
  @FACET@ batch status @PLAN@
  exit 1
}
@FINAL_CMD@ > @FINAL_LOG@ 2>&1 || { cat @FINAL_LOG@; exit 1; }
cat @FINAL_LOG@
)SH";

const char* const kTasksSbatch = R"SH(#!/bin/bash
# facet batch: the @WHAT@ as a SLURM job array, one array task per task of
# @PLAN_FILE@: task i runs `facet batch task PLAN i`@CACHE_NOTE@.
# --mem and --time: the cost model of analysis/batch/batch_plan.cpp for the largest input.
#SBATCH --array=0-@LAST@@THROTTLE@
@HEADER@set -euo pipefail
exec @FACET@ -q batch task @PLAN@ "$SLURM_ARRAY_TASK_ID"
)SH";

const char* const kFinalSbatch = R"SH(#!/bin/bash
# facet batch: the @FINAL@ of @PLAN_FILE@, submitted by submit.sh after the array.
@HEADER@set -euo pipefail
exec @FINAL_CMD@
)SH";

// The fits' summary runs after every array task ended (afterany): it tabulates the fits that
// succeeded and names each failed one with its log (exit 1, so the scheduler shows it). The
// merge runs only after every part succeeded (afterok), and refuses missing parts by itself.
const char* const kSubmit = R"SH(#!/bin/bash
# facet batch: submit the @WHAT@ (tasks.sbatch, a job array), then the @FINAL@
# (final.sbatch, --dependency=@DEP@ on the array).
# --missing: re-submit only the tasks without a result (facet batch status), then the @FINAL@ again.
# Other arguments go to both sbatch calls (e.g. --partition=long, --time=120).
set -euo pipefail
plan=@PLAN@
facet=@FACET@
array=()
if [ "${1:-}" = --missing ]; then
  shift
  # Tasks still queued or running have no result yet either: wait for them first.
  if [ -s "$plan/logs/submitted.txt" ]; then
    ids=$(tr ' ' '\n' < "$plan/logs/submitted.txt" | grep . | paste -sd, -)
    queued=$(squeue -h -j "$ids" -o %i 2>/dev/null | paste -sd' ' - || true)
    if [ -n "$queued" ]; then
      echo "submit.sh --missing: jobs of this plan are still queued or running ($queued); wait for them or scancel them" >&2
      exit 1
    fi
  fi
  missing=$("$facet" batch status "$plan" --missing-indices)
  # The array's throttle (%N, --jobs) goes with the indices: --array on the command line
  # replaces the script's #SBATCH --array, throttle included.
  if [ -z "$missing" ]; then array=(none); else array=(--array="$missing@THROTTLE@"); fi
fi
dep=()
if [ "${array[*]:-}" != none ]; then
  aid=$(sbatch --parsable "${array[@]}" "$@" "$plan/tasks.sbatch")
  aid=${aid%%;*}
  dep=(--dependency=@DEP@:"$aid" --kill-on-invalid-dep=yes)
  echo "submitted job array $aid ($plan/tasks.sbatch${array[0]:+ ${array[0]}})"
else
  echo "every task has its result; submitting only the @FINAL@"
fi
fid=$(sbatch --parsable "${dep[@]}" "$@" "$plan/final.sbatch")
fid=${fid%%;*}
echo "submitted @FINAL@ job $fid ($plan/final.sbatch${dep[0]:+, ${dep[0]}})"
echo "${aid:-} $fid" >> "$plan/logs/submitted.txt"
echo "follow: squeue -j ${aid:+$aid,}$fid; then: $facet batch status $plan"
)SH";

std::string fill(std::string t, const std::map<std::string, std::string>& values) {
  for (const auto& [key, value] : values) {
    const std::string k = "@" + key + "@";
    for (size_t at = t.find(k); at != std::string::npos; at = t.find(k, at + value.size())) t.replace(at, k.size(), value);
  }
  return t;
}

}  // namespace

void write_plan(const BatchPlan& p, bool emit_slurm, bool emit_list) {
  const std::string plan_file = p.dir + "/plan.json";
  std::error_code ec;
  if (fs::exists(plan_file, ec)) {
    // Re-planning the same work into its folder is fine (results and cache stay valid: the
    // cache keys on content); another plan's folder is refused.
    BatchPlan old = read_plan(p.dir);
    bool same = old.kind == p.kind && old.preset == p.preset && old.scene == p.scene &&
                old.size() == p.size() && old.spp == p.spp;
    for (size_t i = 0; same && i < p.size(); ++i)
      same = p.kind == BatchKind::Fit ? old.fits[i].input == p.fits[i].input
                                      : old.parts[i].first_sample == p.parts[i].first_sample &&
                                            old.parts[i].spp == p.parts[i].spp;
    if (!same)
      fail(p.dir, ": holds another plan (", plan_file, "); give another -o folder or remove this one");
  }
  // Every path in the scripts is quoted (sh, sbatch_quoted); a line break cannot be, in a
  // jobs.txt line (one command a line) or an #SBATCH line.
  if (p.dir.find('\n') != std::string::npos || p.facet.find('\n') != std::string::npos)
    fail(quoted(p.dir), ": the plan folder's (or facet's) path holds a line break, which the scripts cannot "
                        "carry (a jobs.txt line, an #SBATCH line); give another -o folder");
  // A backslash in an --output path turns SLURM's patterns off (the %a of each task's log).
  if (emit_slurm && p.dir.find('\\') != std::string::npos)
    fail(p.dir, ": the plan folder's path holds a backslash, which SLURM's --output takes as 'no patterns' "
                "(each task's log, logs/task-%a.log); give another -o folder, or --emit list");
  for (const char* sub : {"", "/logs", "/results"}) {
    fs::create_directories(p.dir + sub, ec);
    if (ec) fail(p.dir + sub, ": cannot create the folder (", ec.message(), ")");
  }
  write_text_file_atomic(plan_file, to_json(p).dump(1) + "\n");
  const bool fit = p.kind == BatchKind::Fit;
  const std::string prefix = fit ? "facet-fit" : "facet-render";
  std::map<std::string, std::string> v = {
      {"WHAT", fit ? str(p.size(), " fits (preset ", p.preset, ")") : str(p.size(), " parts of a ", p.spp, "-spp render")},
      {"PLAN", sh(p.dir)},
      {"PLAN_FILE", p.dir + "/plan.json"},
      {"PARALLEL_LOG", sh(p.dir + "/logs/parallel.joblog")},
      {"FACET", sh(p.facet)},
      {"FINAL", fit ? "summary" : "merge"},
      {"FINAL_CMD", str(sh(p.facet), " -q batch ", fit ? "summary " : "merge ", sh(p.dir))},
      {"FINAL_LOG", sh(p.final_log_path())},
      {"DEP", fit ? "afterany" : "afterok"},
  };
  if (emit_list) {
    std::string jobs;
    for (size_t i = 0; i < p.size(); ++i) jobs += p.task_command(i) + "\n";
    write_text_file_atomic(p.dir + "/jobs.txt", jobs);
    v["JOBS"] = sh(p.dir + "/jobs.txt");
    v["MISSING_JOBS"] = sh(p.dir + "/logs/missing-jobs.txt");
    // At most --jobs tasks at once, else as many as the cores hold tasks of --cpus-per-task.
    v["PARALLEL_JOBS"] = p.max_parallel > 0
                             ? std::to_string(p.max_parallel)
                             : str("$(( $(nproc) / ", p.task.cpus, " > 0 ? $(nproc) / ", p.task.cpus, " : 1 ))");
    write_script(p.dir + "/run-local.sh", fill(kRunLocal, v));
  }
  if (emit_slurm) {
    v["LAST"] = std::to_string(p.size() - 1);
    v["THROTTLE"] = p.max_parallel > 0 ? str("%", p.max_parallel) : "";
    v["CACHE_NOTE"] = fit ? ", fitting through the plan's content-\n# addressed cache (cache/: a re-run of a done fit only reads it back)" : "";
    v["HEADER"] = sbatch_header(p, prefix, p.task, slurm_literal(p.dir) + "/logs/task-%a.log");
    write_script(p.dir + "/tasks.sbatch", fill(kTasksSbatch, v));
    v["HEADER"] = sbatch_header(p, prefix + (fit ? "-summary" : "-merge"), p.final_step,
                                slurm_literal(p.final_log_path()));
    write_script(p.dir + "/final.sbatch", fill(kFinalSbatch, v));
    write_script(p.dir + "/submit.sh", fill(kSubmit, v));
  }
}

BatchPlan read_plan(const std::string& dir_in) {
  const std::string file = dir_in + "/plan.json";
  std::ifstream in(file);
  if (!in) fail(file, ": no such file (not a facet batch folder: make one with facet batch fit or facet batch render)");
  json j;
  try {
    j = json::parse(in);
  } catch (const std::exception& e) {
    fail(file, ": not JSON (", json_message(e.what()), ")");
  }
  BatchPlan p;
  try {
    if (j.at("facet_batch_plan").get<int>() != 1) fail(file, ": facet_batch_plan: version 1 expected");
    std::string kind = j.at("kind");
    if (kind != "fit" && kind != "render") fail(file, ": kind: 'fit' or 'render' expected, not '", kind, "'");
    p.kind = kind == "fit" ? BatchKind::Fit : BatchKind::Render;
    p.dir = j.at("dir");
    p.facet = j.at("facet");
    if (p.kind == BatchKind::Fit) {
      p.preset = j.at("preset");
      for (const auto& f : j.at("fits")) p.fits.push_back({f.at("name"), f.at("input"), f.at("bytes")});
    } else {
      p.scene = j.at("scene");
      p.spp = j.at("spp");
      for (const auto& r : j.at("parts")) p.parts.push_back({r.at("first_sample"), r.at("spp")});
    }
    auto req = [](const json& r) { return TaskRequest{r.at("cpus"), r.at("mem_mb"), r.at("minutes")}; };
    p.task = req(j.at("task_request"));
    p.final_step = req(j.at("final_request"));
    p.max_parallel = j.at("max_parallel");
    p.sbatch_args = j.at("sbatch_args").get<std::vector<std::string>>();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    fail(file, ": ", json_message(e.what()));
  }
  if (p.size() == 0) fail(file, ": the plan has no tasks");
  return p;
}

}  // namespace facet::analysis
