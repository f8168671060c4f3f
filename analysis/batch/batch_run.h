// Running a `facet batch` plan (batch_plan.h): one task, the state of every task, the fits'
// summary table and plot, and the exact merge of a split render. What a scheduler user
// expects: a re-run skips what is done (the fit cache; a part already rendered); a task that
// fails leaves results/<i>.failed with its error, a killed one leaves no result record, and
// both are named with their logs; nothing half-written is ever taken for a result (every
// file is written atomically, the result record last); a merge refuses missing parts; the
// summary's and the merge's sets of outputs replace the previous ones all at once.
#pragma once

#include <string>
#include <vector>

#include "analysis/batch/batch_plan.h"

namespace facet::analysis {

/// Run task `index` of the plan. Threads: $SLURM_CPUS_PER_TASK when set (a SLURM array
/// task), else `threads` (0: every core; `facet batch task` passes the plan's --cpus-per-task). Writes results/<index>.json last on success; on
/// failure writes results/<index>.failed with the error and rethrows. Returns one line for
/// the log ("fitted ...", "reused ...", "rendered ...", "already done ...").
std::string run_batch_task(const BatchPlan& plan, size_t index, int threads = 0);

enum class TaskState {
  Done,      ///< results/<i>.json (and its output) is there
  Failed,    ///< results/<i>.failed: the task ran and reported an error
  NoResult,  ///< a log but no result: still running, or killed (time or memory limit, node failure)
  NotRun,    ///< neither a log nor a result
  Stale,     ///< a fit's result, but its input or its preset changed since (to do again)
};
const char* task_state_name(TaskState s);

struct TaskStatus {
  size_t index = 0;
  std::string name;
  TaskState state = TaskState::NotRun;
  std::string log;     ///< the log's path (it may not exist)
  std::string detail;  ///< the error (Failed), the log's last line (NoResult), the result line (Done)
};
/// A fit's result is stale (TaskState::Stale, to do) when its input is not the file it
/// recorded (the size and mtime as a fast check, then the content hash) or the preset's
/// fingerprint (compress::preset_fingerprint) is not the one it was fitted with.
std::vector<TaskStatus> batch_status(const BatchPlan& plan);
/// A table for people: one line per task that is not done (every task with `all`), then a count.
std::string format_status(const BatchPlan& plan, const std::vector<TaskStatus>& status, bool all);
/// "1,4,7": the tasks that are not done, for `sbatch --array=` (empty when all are done).
std::string missing_indices(const std::vector<TaskStatus>& status);

struct SummaryFiles {
  std::string csv, md, png;
  size_t done = 0, total = 0;
};
/// The fits' summary: DIR/summary/summary.csv and summary.md (one row per material: the fit's size,
/// ratio, BRDF-space errors, time, whether it was reused; a failed or missing task's row says
/// so and names its log; then the error's and the ratio's distribution and the worst fits) and
/// summary.png (gnuplot, 1400×600 at any count: compressed size against nrmse_cos, one point
/// per material, the worst few named; and the error's distribution over the materials).
/// The folder's files replace the previous summary's at once (StagedFolder: a summary killed
/// at any point leaves the previous complete set or the new one, never a mix).
/// Throws facet::Error naming every task that is not done, after writing the files for the
/// done ones (the scheduler marks the summary job failed; `submit.sh --missing` re-runs them).
SummaryFiles write_fit_summary(const BatchPlan& plan);

/// The render's parts merged into DIR/merged/merged.exr + .png (renderer/merge/render_merge.h;
/// the two replace the previous merge's at once) after
/// checking that every planned part is done and holds exactly its planned sample range;
/// throws facet::Error naming each missing part and its log (nothing written) otherwise.
/// Returns the merge's one-line description.
std::string merge_batch_render(const BatchPlan& plan);

}  // namespace facet::analysis
