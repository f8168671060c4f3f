// `facet batch`: a whole database of fits, or one render split into sample ranges, as
// independent tasks for a cluster scheduler (SLURM job arrays) or GNU parallel, with one
// final step after them (analysis/batch/batch_plan.h says what a plan folder holds):
//   facet batch fit DIR_OR_LIST... -o OUT [--preset P] [--emit slurm,list] [--jobs N]
//   facet batch render SCENE.json --parts N [--spp S] -o OUT [--emit slurm,list] [--jobs N]
//   facet batch task OUT I          run task I (what tasks.sbatch and jobs.txt call)
//   facet batch status OUT          name the tasks not done, with their logs (exit 1 if any)
//   facet batch summary OUT         the fits' table (CSV, Markdown) and plot
//   facet batch merge OUT           the render's parts merged (refuses missing parts)
// A thin wrapper over analysis/batch/.
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "analysis/batch/batch_plan.h"
#include "analysis/batch/batch_run.h"
#include "app/commands.h"
#include "brdf/util/error.h"
#include "compress/presets.h"

namespace facet::app {

namespace {

namespace fs = std::filesystem;
using analysis::BatchPlan;

std::string this_executable() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) fail("facet batch: cannot find the facet executable's path (/proc/self/exe: ", ec.message(), ")");
  return p.string();
}

struct Emit {
  bool slurm = false, list = false;
};
Emit parse_emit(const std::vector<std::string>& values) {
  Emit e;
  for (const auto& v : values) {
    if (v == "slurm") e.slurm = true;
    else if (v == "list") e.list = true;
    else fail("--emit ", v, ": 'slurm' or 'list' expected");
  }
  if (!e.slurm && !e.list) e.slurm = e.list = true;
  return e;
}

void print_plan(const BatchPlan& p, const Emit& e) {
  std::cout << "planned " << p.size() << (p.kind == analysis::BatchKind::Fit ? " fits" : " render parts") << " in "
            << p.dir << " (plan.json)\n";
  std::cout << "  each task: " << p.task.cpus << " CPUs, " << p.task.mem_mb << " MB, " << p.task.minutes << " min\n";
  if (e.slurm)
    std::cout << "SLURM:  " << p.dir << "/submit.sh          (tasks.sbatch as a job array, then final.sbatch)\n";
  if (e.list)
    std::cout << "local:  " << p.dir << "/run-local.sh       (GNU parallel over " << p.dir << "/jobs.txt, then the "
              << (p.kind == analysis::BatchKind::Fit ? "summary" : "merge") << ")\n";
  std::cout << "status: " << p.facet << " batch status " << p.dir << "\n";
}

void add_sched_options(CLI::App* cmd, std::vector<std::string>& emit, analysis::SchedulerOptions& sched) {
  cmd->add_option("--emit", emit, "what to write: slurm (sbatch scripts, submit.sh), list (jobs.txt, run-local.sh); default both")
      ->delimiter(',');
  cmd->add_option("--jobs", sched.max_parallel, "at most this many tasks at once (SLURM array throttle %N, parallel -j N); 0: no limit")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--cpus-per-task", sched.cpus, "CPUs per task (sbatch --cpus-per-task; the task's threads)")->check(CLI::Range(1, 4096));
  cmd->add_option("--mem", sched.mem_mb, "memory per task in MB (sbatch --mem)")->check(CLI::PositiveNumber);
  cmd->add_option("--time", sched.minutes, "time limit per task in minutes (sbatch --time)")->check(CLI::PositiveNumber);
  cmd->add_option("--sbatch", sched.sbatch_args, "an extra #SBATCH line for the scripts, e.g. --sbatch=--partition=long (repeatable)");
}

}  // namespace

void add_batch_command(CLI::App& app) {
  auto* batch = app.add_subcommand("batch", "plan and run many fits, or one split render, as scheduler jobs (SLURM, GNU parallel)");
  batch->require_subcommand(1);

  {
    auto* cmd = batch->add_subcommand("fit", "plan the fits of many material files as a job array plus a summary");
    struct Args {
      std::vector<std::string> inputs, emit;
      std::string out, preset = "default";
      analysis::SchedulerOptions sched;
    };
    auto a = std::make_shared<Args>();
    cmd->add_option("inputs", a->inputs, "folders of .bsdf/.binary files, lists of files (one a line), or files")
        ->required()
        ->expected(1, -1);
    cmd->add_option("-o,--output", a->out, "the plan folder (logs, results, cache and summary go in it)")->required();
    cmd->add_option("--preset", a->preset, "fit preset (paper | tiny | default | fine)")
        ->check(CLI::IsMember(compress::preset_names()));
    add_sched_options(cmd, a->emit, a->sched);
    cmd->callback([a] {
      Emit e = parse_emit(a->emit);
      analysis::FitPlanOptions o;
      o.preset = a->preset;
      o.sched = a->sched;
      analysis::SkippedInputs skipped;
      BatchPlan p = analysis::make_fit_plan(analysis::collect_fit_inputs(a->inputs, &skipped), a->out,
                                            this_executable(), o);
      analysis::write_plan(p, e.slurm, e.list);
      print_plan(p, e);
      if (!skipped.hidden.empty()) std::cout << "  " << analysis::describe_skipped(skipped) << " (not planned)\n";
    });
  }
  {
    auto* cmd = batch->add_subcommand("render", "plan one render split into sample ranges as a job array plus its merge");
    struct Args {
      std::string scene, out;
      std::vector<std::string> emit;
      int parts = 0;
      int64_t spp = 0;
      analysis::SchedulerOptions sched = analysis::RenderPlanOptions{}.sched;
    };
    auto a = std::make_shared<Args>();
    cmd->add_option("scene", a->scene, "scene file (JSON, scenes/README.md)")->required()->check(CLI::ExistingFile);
    cmd->add_option("--parts", a->parts, "number of parts (array tasks)")->required()->check(CLI::Range(1, 100000));
    cmd->add_option("--spp", a->spp, "samples per pixel of the whole render (default: the scene's)")->check(CLI::Range(1, 1 << 24));
    cmd->add_option("-o,--output", a->out, "the plan folder (parts/, logs/, merged/merged.exr + merged.png)")->required();
    add_sched_options(cmd, a->emit, a->sched);
    cmd->callback([a] {
      Emit e = parse_emit(a->emit);
      analysis::RenderPlanOptions o;
      o.parts = a->parts;
      o.spp = a->spp;
      o.sched = a->sched;
      BatchPlan p = analysis::make_render_plan(a->scene, a->out, this_executable(), o);
      analysis::write_plan(p, e.slurm, e.list);
      print_plan(p, e);
    });
  }
  {
    auto* cmd = batch->add_subcommand("task", "run one task of a plan (what tasks.sbatch and jobs.txt call)");
    struct Args {
      std::string dir;
      long long index = -1;
      int threads = -1;
    };
    auto a = std::make_shared<Args>();
    cmd->add_option("plan", a->dir, "the plan folder")->required();
    cmd->add_option("index", a->index, "task index (0-based; $SLURM_ARRAY_TASK_ID)")->required()->check(CLI::NonNegativeNumber);
    cmd->add_option("--threads", a->threads, "threads when not in a SLURM task (0: every core; default: the plan's --cpus-per-task)")
        ->check(CLI::NonNegativeNumber);
    cmd->callback([a] {
      BatchPlan p = analysis::read_plan(a->dir);
      const int threads = capped_threads(a->threads >= 0 ? a->threads : p.task.cpus);
      std::cout << analysis::run_batch_task(p, size_t(a->index), threads) << "\n";
    });
  }
  {
    auto* cmd = batch->add_subcommand("status", "the plan's tasks that are not done, with their logs; exit 1 if any");
    struct Args {
      std::string dir;
      bool all = false, indices = false, commands = false;
    };
    auto a = std::make_shared<Args>();
    cmd->add_option("plan", a->dir, "the plan folder")->required();
    cmd->add_flag("--all", a->all, "list the done tasks too");
    auto* idx = cmd->add_flag("--missing-indices", a->indices, "print only the indices not done (1,4,7) for sbatch --array=");
    cmd->add_flag("--missing-commands", a->commands, "print only the jobs.txt lines of the tasks not done")->excludes(idx);
    cmd->callback([a] {
      BatchPlan p = analysis::read_plan(a->dir);
      auto st = analysis::batch_status(p);
      if (a->indices) {
        std::cout << analysis::missing_indices(st) << "\n";
        return;
      }
      if (a->commands) {
        for (const auto& s : st)
          if (s.state != analysis::TaskState::Done) std::cout << p.task_command(s.index) << "\n";
        return;
      }
      std::cout << analysis::format_status(p, st, a->all);
      if (!analysis::missing_indices(st).empty()) {
        std::cout.flush();
        std::exit(1);
      }
    });
  }
  {
    auto* cmd = batch->add_subcommand("summary", "the fits' table (summary/summary.csv, summary.md) and plot (summary.png)");
    auto dir = std::make_shared<std::string>();
    cmd->add_option("plan", *dir, "the plan folder")->required();
    cmd->callback([dir] {
      analysis::SummaryFiles f = analysis::write_fit_summary(analysis::read_plan(*dir));
      std::cout << f.done << " of " << f.total << " fits: wrote " << f.csv << ", " << f.md << ", " << f.png << "\n";
    });
  }
  {
    auto* cmd = batch->add_subcommand("merge", "merge a split render's parts (every part must be done)");
    auto dir = std::make_shared<std::string>();
    cmd->add_option("plan", *dir, "the plan folder")->required();
    cmd->callback([dir] { std::cout << analysis::merge_batch_render(analysis::read_plan(*dir)) << "\n"; });
  }
}

}  // namespace facet::app
