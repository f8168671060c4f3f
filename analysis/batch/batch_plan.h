// `facet batch`: work that outgrows one machine (DESIGN.md "Scale") as independent tasks a
// scheduler runs — the fits of a whole folder or list of material files, or one render split
// into disjoint sample ranges — plus one final step after them (the fits' summary table, the
// exact merge of the render's parts). A plan is a folder:
//   plan.json         what each task does (the plan's only source of truth)
//   jobs.txt          one shell command per task (GNU parallel, xargs), its log beside it
//   tasks.sbatch      a SLURM job array, one array task per plan task (#SBATCH --array=0-(N-1),
//                     --mem and --time from the cost model below), task i logging to logs/task-i.log
//   final.sbatch      the summary (fits) or merge (render), submitted after the array
//   submit.sh         sbatch of both with the dependency; `submit.sh --missing` re-submits only
//                     the tasks without a result; run-local.sh does the same through GNU parallel
//   logs/ results/    task logs; results/<i>.json when task i is done, <i>.failed when it failed
// Every command is `facet batch task PLAN_DIR I`, `facet batch summary|merge PLAN_DIR`: the
// scripts hold no logic of their own, so SLURM, GNU parallel and a shell loop run the same plan.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace facet::analysis {

enum class BatchKind { Fit, Render };

struct FitTask {
  std::string name;    ///< unique in the plan: the file's stem (plus its index if stems repeat)
  std::string input;   ///< absolute path of the material file
  uint64_t bytes = 0;  ///< its size when planned
};

struct RenderPart {
  int64_t first_sample = 0, spp = 0;
};

/// What a cluster is asked for, per array task.
struct TaskRequest {
  int cpus = 2;         ///< --cpus-per-task
  int64_t mem_mb = 0;   ///< --mem (MB)
  int64_t minutes = 0;  ///< --time (minutes)
};

struct BatchPlan {
  BatchKind kind = BatchKind::Fit;
  std::string dir;      ///< absolute plan folder
  std::string facet;    ///< absolute path of the facet executable the scripts call
  // Fits.
  std::string preset = "default";
  std::vector<FitTask> fits;
  // Render.
  std::string scene;    ///< absolute path of the scene file
  int64_t spp = 0;
  std::vector<RenderPart> parts;
  // Scheduling.
  TaskRequest task, final_step;
  int max_parallel = 0;                    ///< array throttle (%N) / parallel -j; 0: no limit / every core
  std::vector<std::string> sbatch_args;    ///< extra #SBATCH lines (--partition=..., --account=...)

  size_t size() const { return kind == BatchKind::Fit ? fits.size() : parts.size(); }
  std::string task_name(size_t i) const;
  std::string cache_dir() const { return dir + "/cache"; }
  std::string log_path(size_t i) const;          ///< logs/task-<i>.log
  std::string final_log_path() const;            ///< logs/summary.log or logs/merge.log
  std::string result_path(size_t i) const;       ///< results/<i>.json
  std::string failure_path(size_t i) const;      ///< results/<i>.failed
  std::string part_stem(size_t i) const;         ///< parts/part-<i> (render)
  /// The final step's outputs, each set in a folder of its own, replaced all at once
  /// (StagedFolder): merged/merged.exr + .png; summary/summary.csv, .md, .png (+ the plot's data).
  std::string merged_dir() const { return dir + "/merged"; }
  std::string merged_stem() const { return merged_dir() + "/merged"; }
  std::string summary_dir() const { return dir + "/summary"; }
  std::string summary_stem() const { return summary_dir() + "/summary"; }  ///< .csv .md .png
  std::string task_command(size_t i) const;      ///< the jobs.txt line of task i (log redirected)
};

/// What a folder scan left out: hidden files (a name starting with '.'), among them the
/// atomic writer's temporaries (".NAME.tmpPID-N.EXT", brdf/util/atomic_file.h) of a write that
/// was interrupted.
struct SkippedInputs {
  std::vector<std::string> hidden;  ///< every hidden material file skipped (temporaries included)
  size_t temporaries = 0;           ///< of them, the atomic writer's temporaries
};

/// The inputs of `facet batch fit`: each argument a folder (its .bsdf and .binary files, sorted,
/// not recursive, hidden files and temporaries skipped and counted in `skipped`), a list file
/// (one path a line, relative to the list's folder; blank lines and '#' comments skipped) or a
/// material file. Throws facet::Error naming the argument or the list's line for a missing
/// file, a folder without material files, or no inputs at all.
std::vector<std::string> collect_fit_inputs(const std::vector<std::string>& args, SkippedInputs* skipped = nullptr);

/// "skipped 2 hidden files (1 a temporary of an interrupted write): .a.tmp12-0.bsdf, .b.bsdf"
/// (empty when nothing was skipped).
std::string describe_skipped(const SkippedInputs& skipped);

/// The cluster request of one fit (cost model in batch_plan.cpp, measured).
TaskRequest fit_request(const std::string& preset, uint64_t input_bytes);

/// What every task asks the scheduler for, as the command line gives it.
struct SchedulerOptions {
  int cpus = 2, max_parallel = 0;
  int64_t mem_mb = 0, minutes = 0;  ///< fits: 0 is from the cost model (the largest input's)
  std::vector<std::string> sbatch_args;
};

struct FitPlanOptions {
  std::string preset = "default";
  SchedulerOptions sched;
};
BatchPlan make_fit_plan(const std::vector<std::string>& inputs, const std::string& dir, const std::string& facet_exe,
                        const FitPlanOptions& options);

struct RenderPlanOptions {
  int parts = 4;
  int64_t spp = 0;  ///< 0: the scene's
  SchedulerOptions sched{2, 0, 4096, 60, {}};
};
/// `spp` samples split into `parts` consecutive ranges as equal as they can be.
BatchPlan make_render_plan(const std::string& scene, const std::string& dir, const std::string& facet_exe,
                           const RenderPlanOptions& options);
/// The ranges of make_render_plan: sizes differ by at most one, in order, covering [0, spp).
std::vector<RenderPart> split_samples(int64_t spp, int parts);

/// Write plan.json and the scripts (`emit_slurm`: tasks.sbatch, final.sbatch, submit.sh;
/// `emit_list`: jobs.txt, run-local.sh), creating the folder, logs/ and results/. Each file
/// is written atomically. Throws facet::Error naming the folder if it holds another plan.
void write_plan(const BatchPlan& plan, bool emit_slurm, bool emit_list);

/// Read DIR/plan.json; throws facet::Error naming the file and the key.
BatchPlan read_plan(const std::string& dir);

}  // namespace facet::analysis
