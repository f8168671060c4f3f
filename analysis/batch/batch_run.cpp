// Running a `facet batch` plan: tasks, their state, the fits' summary, the render's merge
// (see batch_run.h).
#include "analysis/batch/batch_run.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "analysis/compare/gnuplot.h"
#include "brdf/util/atomic_file.h"
#include "brdf/util/error.h"
#include "compress/fbrdf_file.h"
#include "compress/fit_cache.h"
#include "compress/presets.h"
#include "compress/report.h"
#include "renderer/merge/render_merge.h"
#include "renderer/render.h"
#include "renderer/scene/scene_loader.h"

namespace facet::analysis {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

int task_threads(int threads) {
  if (const char* s = std::getenv("SLURM_CPUS_PER_TASK")) {
    char* end = nullptr;
    long n = std::strtol(s, &end, 10);
    if (end != s && *end == '\0' && n > 0 && n < 1 << 16) return int(n);
  }
  return threads;
}

json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path, ": cannot open");
  try {
    return json::parse(in);
  } catch (const std::exception& e) {
    fail(path, ": not JSON (", e.what(), ")");
  }
}

/// What a fit's result records of its input: size and mtime (the fast check) and the content
/// hash (FNV-1a 64, hex), read before the fit.
json input_record(const std::string& path) {
  std::error_code ec;
  const uint64_t bytes = fs::file_size(path, ec);
  if (ec) fail(path, ": cannot read the file's size (", ec.message(), ")");
  const auto mtime = fs::last_write_time(path, ec);
  if (ec) fail(path, ": cannot read the file's time (", ec.message(), ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, ": cannot open file");
  std::vector<char> buf(1 << 20);
  uint64_t h = 0xcbf29ce484222325ull;
  while (in) {
    in.read(buf.data(), std::streamsize(buf.size()));
    h = compress::fnv1a64(buf.data(), size_t(in.gcount()), h);
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return {{"bytes", bytes}, {"mtime_ns", int64_t(mtime.time_since_epoch().count())}, {"fnv1a64", std::string(hex)}};
}

/// Why a done fit's result no longer stands for its input and preset ("" if it does).
std::string stale_reason(const BatchPlan& p, size_t i, const json& r) {
  const FitTask& t = p.fits[i];
  const std::string fingerprint = compress::preset_fingerprint(compress::make_preset(p.preset));
  if (!r.contains("input_file") || !r.contains("preset_fingerprint"))
    return str(p.result_path(i), ": no record of the input and preset it was fitted from (an older facet): to do again");
  if (r.at("preset_fingerprint") != fingerprint)
    return str("the preset '", p.preset, "' changed since the fit (its contents or the fitter: another fingerprint)");
  const json& was = r.at("input_file");
  std::error_code ec;
  const uint64_t bytes = fs::file_size(t.input, ec);
  if (ec) return str(t.input, ": cannot read the file (", ec.message(), ")");
  const auto mtime = fs::last_write_time(t.input, ec);
  if (!ec && was.value("bytes", uint64_t(0)) == bytes &&
      was.value("mtime_ns", int64_t(0)) == int64_t(mtime.time_since_epoch().count()))
    return {};  // size and time as recorded: the same file
  const json now = input_record(t.input);
  if (now.at("fnv1a64") == was.value("fnv1a64", std::string())) return {};  // touched, not changed
  return str(t.input, " changed since its fit (", was.value("bytes", uint64_t(0)), " bytes then, ", bytes,
             " now; another content hash)");
}

std::string last_line(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

/// Whether part i's EXR holds exactly its planned samples (a header read, no pixels).
std::string part_problem(const BatchPlan& p, size_t i) {
  const std::string exr = p.part_stem(i) + ".exr";
  if (!fs::exists(exr)) return exr + ": missing";
  try {
    render::RenderPart part = render::read_render_part(exr);
    const RenderPart& want = p.parts[i];
    std::vector<render::SampleRange> r{{want.first_sample, want.first_sample + want.spp}};
    if (part.ranges != r)
      return str(exr, ": samples ", part.meta["facet:sample_ranges"], ", planned ",
                 render::format_sample_ranges(r));
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

}  // namespace

std::string run_batch_task(const BatchPlan& p, size_t i, int threads_in) {
  if (i >= p.size()) fail(p.dir, "/plan.json: no task ", i, " (the plan has ", p.size(), ", 0 to ", p.size() - 1, ")");
  const int threads = task_threads(threads_in);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string result = p.result_path(i), failed = p.failure_path(i);
  std::error_code ec;
  fs::remove(failed, ec);
  try {
    json rec = {{"index", i}, {"name", p.task_name(i)}, {"host", host_name()}, {"threads", threads}};
    std::string line;
    if (p.kind == BatchKind::Fit) {
      const FitTask& t = p.fits[i];
      compress::CompressOptions o;
      o.preset = p.preset;
      o.cache_dir = p.cache_dir();
      o.threads = threads;
      o.progress = false;
      rec["input_file"] = input_record(t.input);  // before the fit: an edit during it makes it stale
      rec["preset_fingerprint"] = compress::preset_fingerprint(compress::make_preset(p.preset));
      compress::CachedFit f = compress::fit_cached(t.input, o);
      rec["input"] = t.input;
      rec["cache"] = f.cache_path;
      rec["reused"] = f.reused;
      rec["report"] = f.summary.to_json();  // the same summary fitted now or reused
      line = str(f.reused ? "reused " : "fitted ", t.name, " (", t.input, ") -> ", f.cache_path);
    } else {
      if (fs::exists(result) && part_problem(p, i).empty())
        return str("already done: ", p.part_stem(i), ".exr (samples ", p.parts[i].first_sample, "-",
                   p.parts[i].first_sample + p.parts[i].spp, ")");
      render::require_image_io();  // a missing image module fails the task now, not after the render
      render::SceneOptions so;
      so.spp = int(p.parts[i].spp);
      so.output = p.part_stem(i);
      so.threads = threads;
      render::Scene scene = render::load_scene(p.scene, so);
      render::RenderOptions ro;
      ro.progress = false;
      ro.first_sample = int(p.parts[i].first_sample);
      render::RenderResult r = render::render(scene, ro);
      render::write_render_outputs(r, scene, p.part_stem(i));
      rec["exr"] = p.part_stem(i) + ".exr";
      rec["first_sample"] = p.parts[i].first_sample;
      rec["spp"] = p.parts[i].spp;
      line = str("rendered ", p.part_stem(i), ".exr: ", render::summary_line(r));
    }
    rec["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rec["line"] = line;
    write_text_file_atomic(result, rec.dump(1) + "\n");
    return line;
  } catch (const std::exception& e) {
    fs::remove(result, ec);
    try {
      write_text_file_atomic(failed, str("task ", i, " (", p.task_name(i), ") on ", host_name(), ": ", e.what(), "\n"));
    } catch (const std::exception&) {
      // The original error is the one to report.
    }
    throw;
  }
}

const char* task_state_name(TaskState s) {
  switch (s) {
    case TaskState::Done: return "done";
    case TaskState::Failed: return "FAILED";
    case TaskState::NoResult: return "no result (running, or killed: time or memory limit?)";
    case TaskState::NotRun: return "not run";
    case TaskState::Stale: return "stale (to do again)";
  }
  return "?";
}

std::vector<TaskStatus> batch_status(const BatchPlan& p) {
  std::vector<TaskStatus> out;
  for (size_t i = 0; i < p.size(); ++i) {
    TaskStatus s;
    s.index = i;
    s.name = p.task_name(i);
    s.log = p.log_path(i);
    if (fs::exists(p.failure_path(i))) {
      s.state = TaskState::Failed;
      s.detail = last_line(p.failure_path(i));
    } else if (fs::exists(p.result_path(i))) {
      s.state = TaskState::Done;
      std::string problem;
      try {
        json r = read_json(p.result_path(i));
        s.detail = r.value("line", "");
        if (p.kind == BatchKind::Fit) {
          std::string cache = r.at("cache");
          if (!fs::exists(cache)) problem = cache + ": the fit it names is gone";
          else if (std::string why = stale_reason(p, i, r); !why.empty()) {
            s.state = TaskState::Stale;
            s.detail = why;
          }
        } else {
          problem = part_problem(p, i);
        }
      } catch (const std::exception& e) {
        problem = e.what();
      }
      if (!problem.empty()) {
        s.state = TaskState::Failed;
        s.detail = "its result is unusable: " + problem;
      }
    } else if (fs::exists(s.log)) {
      s.state = TaskState::NoResult;
      s.detail = last_line(s.log);
    }
    out.push_back(s);
  }
  return out;
}

std::string format_status(const BatchPlan& p, const std::vector<TaskStatus>& st, bool all) {
  std::ostringstream o;
  size_t done = 0;
  for (const auto& s : st) {
    done += s.state == TaskState::Done;
    if (s.state == TaskState::Done && !all) continue;
    o << "task " << s.index << " " << s.name << ": " << task_state_name(s.state);
    if (s.state != TaskState::NotRun) o << "\n  log: " << s.log;
    if (!s.detail.empty()) o << "\n  " << s.detail;
    o << "\n";
  }
  o << done << " of " << st.size() << " tasks done (" << p.dir << ")";
  if (done < st.size())
    o << "; re-run the others: " << p.dir << "/submit.sh --missing (SLURM) or " << p.dir
      << "/run-local.sh --missing";
  o << "\n";
  return o.str();
}

std::string missing_indices(const std::vector<TaskStatus>& st) {
  std::string s;
  for (const auto& t : st)
    if (t.state != TaskState::Done) {
      if (!s.empty()) s += ',';
      s += std::to_string(t.index);
    }
  return s;
}

namespace {

/// A CSV field: quoted when it holds a comma, a quote or a line break.
std::string csv(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}
/// A Markdown table cell: | and line breaks escaped.
std::string md(const std::string& s) {
  std::string o;
  for (char c : s) o += c == '|' ? std::string("\\|") : c == '\n' ? std::string(" ") : std::string(1, c);
  return o;
}
std::string num(double x, int digits = 4) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, x);
  return b;
}

}  // namespace

SummaryFiles write_fit_summary(const BatchPlan& p) {
  if (p.kind != BatchKind::Fit) fail(p.dir, ": a render plan (its final step is facet batch merge)");
  const auto st = batch_status(p);
  SummaryFiles out{p.summary_stem() + ".csv", p.summary_stem() + ".md", p.summary_stem() + ".png", 0, st.size()};
  const char* cols[] = {"material", "input", "state", "input_bytes", "output_bytes", "ratio", "nrmse_cos",
                        "nrmse_cos_peak", "nrmse_cos_grazing", "nrmse_cos_rest", "fit_seconds", "task_seconds",
                        "reused", "host", "fbrdf", "log"};
  std::string c, m;
  for (const char* col : cols) c += std::string(c.empty() ? "" : ",") + col;
  c += "\n";
  m = str("# facet batch fit: ", st.size(), " materials, preset ", p.preset, "\n\n",
          "| material | state | input MB | output bytes | ratio | nrmse_cos | peak | >80 deg | rest | fit s | reused |\n",
          "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
  std::string dat = "# index ratio nrmse_cos name\n";
  double fit_s = 0, task_s = 0;
  std::string not_done;
  for (const auto& s : st) {
    const FitTask& t = p.fits[s.index];
    std::vector<std::string> row(std::size(cols));
    row[0] = t.name;
    row[1] = t.input;
    row[2] = s.state == TaskState::Done     ? "done"
             : s.state == TaskState::Failed ? "failed"
             : s.state == TaskState::Stale  ? "stale"
                                            : "missing";
    row[15] = s.log;
    if (s.state == TaskState::Done) {
      json r = read_json(p.result_path(s.index));
      if (!r.contains("report")) fail(p.result_path(s.index), ": no key 'report' (the fit's summary)");
      const compress::FitSummary rep = compress::FitSummary::from_json(r.at("report"), p.result_path(s.index));
      double ratio = rep.ratio, err = rep.overall.nrmse;
      row[3] = std::to_string(rep.input_bytes);
      row[4] = std::to_string(rep.output_bytes);
      row[5] = num(ratio, 6);
      row[6] = num(err, 6);
      row[7] = num(rep.peak.nrmse, 6);
      row[8] = num(rep.grazing.nrmse, 6);
      row[9] = num(rep.rest.nrmse, 6);
      double fs_ = rep.total_seconds;
      row[10] = num(fs_, 6);
      row[11] = num(r.at("seconds"), 6);
      row[12] = r.at("reused").get<bool>() ? "yes" : "no";
      row[13] = r.value("host", "");
      row[14] = r.at("cache");
      fit_s += fs_;
      task_s += r.at("seconds").get<double>();
      ++out.done;
      m += str("| ", md(t.name), " | done | ", num(double(t.bytes) / 1e6, 3), " | ", row[4], " | ", num(ratio), " | ",
               num(err), " | ", num(rep.peak.nrmse), " | ", num(rep.grazing.nrmse),
               " | ", num(rep.rest.nrmse), " | ", num(fs_, 3), " | ", row[12], " |\n");
      if (ratio > 0 && err > 0) dat += str(s.index, " ", num(ratio, 8), " ", num(err, 8), " ", t.name, "\n");
    } else {
      m += str("| ", md(t.name), " | **", row[2], "**: see `", md(s.log), "` | ", num(double(t.bytes) / 1e6, 3),
               " | | | | | | | | |\n");
      not_done += str("\n  task ", s.index, " ", t.name, ": ", task_state_name(s.state), s.state == TaskState::NotRun ? ", no log yet: " : ", log ", s.log,
                      s.detail.empty() ? "" : "\n    " + s.detail);
    }
    for (size_t k = 0; k < row.size(); ++k) {
      if (k) c += ',';
      c += csv(row[k]);
    }
    c += "\n";
  }
  m += str("\n", out.done, " of ", st.size(), " fits done; the fits took ", num(fit_s, 4), " s (sum of the fits' own times), the tasks ",
           num(task_s, 4), " s in all.\n");
  write_text_file_atomic(out.csv, c);
  write_text_file_atomic(out.md, m);
  if (out.done > 0) {
    // Ratio and error per material, two panels on log axes with the materials' names as ticks.
    const fs::path png(out.png);
    const std::string stem = png.stem().string();
    const fs::path dir = png.parent_path();
    std::ostringstream g;
    const int width = std::max(700, int(40 * st.size()) + 200);
    g << "# facet batch fit summary: compression ratio and BRDF-space error per material.\n"
      << "if (!exists(\"outfile\")) outfile = " << gnuplot_path(png.filename().string()) << "\n"
      << "set terminal pngcairo size " << width << ",800 noenhanced font 'Sans,10' background rgb 'white'\n"
      << "set output outfile\nset multiplot layout 2,1 title " << gnuplot_text(str("facet batch fit: ", out.done, " of ", st.size(), " materials, preset ", p.preset)) << "\n"
      << "set style fill solid 0.7\nset boxwidth 0.7\nset grid ytics\nset logscale y\nset xrange [-0.6:" << st.size() - 0.4 << "]\n"
      << "set lmargin at screen 0.09\nset rmargin at screen 0.90\n"  // the panels' x axes line up
      << "set format x ''\nset ylabel 'compression ratio (like for like)'\n"
      << "plot " << gnuplot_path(stem + ".dat") << " using 1:2 with boxes lc rgb '#3b6ea5' notitle\n"
      << "set xtics rotate by -45 scale 0\nset format x '%g'\nset ylabel 'nrmse_cos (validation pairs)'\n"
      << "plot " << gnuplot_path(stem + ".dat") << " using 1:3:xtic(4) with boxes lc rgb '#c0504d' notitle\n"
      << "unset multiplot\n";
    write_text_file_atomic((dir / (stem + ".dat")).string(), dat);
    write_text_file_atomic((dir / (stem + ".gp")).string(), g.str());
    run_gnuplot_to_png((dir / (stem + ".gp")).string(), out.png, "cd " + gnuplot_path(dir.string()));
  }
  if (out.done < st.size())
    fail(st.size() - out.done, " of ", st.size(), " fits of ", p.dir, " are not done (the summary lists the ", out.done,
         " that are):", not_done, "\n  re-run them: ", p.dir, "/submit.sh --missing (SLURM) or ", p.dir,
         "/run-local.sh --missing");
  return out;
}

std::string merge_batch_render(const BatchPlan& p) {
  if (p.kind != BatchKind::Render) fail(p.dir, ": a fit plan (its final step is facet batch summary)");
  const auto st = batch_status(p);
  std::string missing;
  size_t n_missing = 0;
  std::vector<std::string> files;
  for (const auto& s : st) {
    files.push_back(p.part_stem(s.index) + ".exr");
    if (s.state == TaskState::Done) continue;
    ++n_missing;
    missing += str("\n  part ", s.index, " (samples ", p.parts[s.index].first_sample, "-",
                   p.parts[s.index].first_sample + p.parts[s.index].spp, "): ", task_state_name(s.state), s.state == TaskState::NotRun ? ", no log yet: " : ", log ", s.log,
                   s.detail.empty() ? "" : "\n    " + s.detail);
  }
  if (n_missing)
    fail(n_missing, " of ", st.size(), " parts of ", p.dir, " are not done; nothing merged:", missing,
         "\n  re-run them: ", p.dir, "/submit.sh --missing (SLURM) or ", p.dir, "/run-local.sh --missing");
  render::MergedRender m = render::merge_render_files(files);
  const std::vector<render::SampleRange> whole{{0, p.spp}};
  if (render::format_sample_ranges(m.ranges) != render::format_sample_ranges(whole))  // adjacent ranges joined
    fail(p.dir, ": the parts hold samples ", render::format_sample_ranges(m.ranges), ", the plan ",
         render::format_sample_ranges(whole), "; nothing merged");
  render::write_merged_render(m, p.merged_stem());
  return str("merged ", files.size(), " parts: ", m.mean.width, "×", m.mean.height, ", ", m.spp, " spp (samples ",
             m.meta.at("facet:sample_ranges"), "), ", m.nan_samples, " NaN/Inf samples dropped -> ", p.merged_stem(),
             ".exr and .png");
}

}  // namespace facet::analysis
