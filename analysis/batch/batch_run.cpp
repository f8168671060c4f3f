// Running a `facet batch` plan: tasks, their state, the fits' summary, the render's merge
// (see batch_run.h).
#include "analysis/batch/batch_run.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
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
    fail(path, ": not JSON (", json_message(e.what()), ")");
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
  const uint64_t h = compress::hash_file(path);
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

/// One done fit on the summary's plot.
struct PlotPoint {
  std::string name;
  double output_bytes, ratio, nrmse;
};

constexpr size_t kLabelledWorst = 5;  // the worst fits named on the plot and in the table

/// The fits, worst (largest nrmse_cos) first.
std::vector<const PlotPoint*> by_error(const std::vector<PlotPoint>& points) {
  std::vector<const PlotPoint*> v;
  for (const auto& q : points) v.push_back(&q);
  std::stable_sort(v.begin(), v.end(), [](const PlotPoint* a, const PlotPoint* b) { return a->nrmse > b->nrmse; });
  return v;
}

/// The value at fraction f of the sorted values (nearest rank).
double quantile(std::vector<double> v, double f) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(std::ceil(f * double(v.size()))) - (f > 0 ? 1 : 0))];
}

/// The plot's table: the error's and the ratio's distribution, and the worst fits.
std::string error_distribution_markdown(const std::vector<PlotPoint>& points) {
  if (points.empty()) return {};
  std::vector<double> e, r;
  for (const auto& q : points) {
    e.push_back(q.nrmse);
    r.push_back(q.ratio);
  }
  std::string m = str("\n## Distribution (summary.png)\n\n", points.size(),
                      " fits: size against error, one point per material, the worst ", std::min(kLabelledWorst, points.size()),
                      " named; and the error's distribution over the materials.\n\n",
                      "| | min | p10 | p50 | p90 | max |\n|---|---:|---:|---:|---:|---:|\n");
  for (const auto& [name, v] : {std::pair<const char*, const std::vector<double>*>{"nrmse_cos", &e}, {"ratio", &r}})
    m += str("| ", name, " | ", num(quantile(*v, 0)), " | ", num(quantile(*v, 0.1)), " | ", num(quantile(*v, 0.5)), " | ",
             num(quantile(*v, 0.9)), " | ", num(quantile(*v, 1)), " |\n");
  m += "\nThe worst fits by nrmse_cos:\n\n| material | nrmse_cos | ratio | output bytes |\n|---|---:|---:|---:|\n";
  const auto worst = by_error(points);
  for (size_t k = 0; k < worst.size() && k < kLabelledWorst; ++k)
    m += str("| ", md(worst[k]->name), " | ", num(worst[k]->nrmse), " | ", num(worst[k]->ratio), " | ",
             num(worst[k]->output_bytes, 10), " |\n");
  return m;
}

/// A name as a gnuplot data column: double-quoted, its own double quotes made single.
std::string data_text(const std::string& s) {
  std::string o = "\"";
  for (char c : s) o += c == '"' ? '\'' : c == '\n' ? ' ' : c;
  return o + "\"";
}

/// summary.png, the same size at 10 fits or 1000: left, compressed size against nrmse_cos
/// (log axes, one point per material, the worst few named); right, nrmse_cos's distribution
/// over the materials (the fraction of them at or below each error).
void write_summary_plot(const std::vector<PlotPoint>& points, const std::string& png_path, const std::string& title) {
  const fs::path png(png_path);
  const std::string stem = png.stem().string();
  const fs::path dir = png.parent_path();
  std::string all = "# output_bytes ratio nrmse_cos name\n", worst = "# output_bytes nrmse_cos name (the worst)\n",
              cdf = "# nrmse_cos fraction_of_materials_at_or_below\n";
  for (const auto& q : points)
    all += str(num(q.output_bytes, 10), " ", num(q.ratio, 8), " ", num(q.nrmse, 8), " ", data_text(q.name), "\n");
  const auto by = by_error(points);
  for (size_t k = 0; k < by.size() && k < kLabelledWorst; ++k)
    worst += str(num(by[k]->output_bytes, 10), " ", num(by[k]->nrmse, 8), " ", data_text(by[k]->name), "\n");
  for (size_t k = 0; k < by.size(); ++k)  // ascending
    cdf += str(num(by[by.size() - 1 - k]->nrmse, 8), " ", num(double(k + 1) / double(by.size()), 8), "\n");
  // The worst named beside their points; a name that would overprint an earlier one (the worst
  // fits often have about the same error and size) moves down a line at a time until it does
  // not. Overlap is judged in the log axes' fractions, as gnuplot will draw them (whole decades).
  auto decades = [](double lo, double hi) {
    return std::max(1.0, std::ceil(std::log10(hi)) - std::floor(std::log10(lo)));
  };
  double e_lo = by.back()->nrmse, e_hi = by.front()->nrmse, s_lo = 1e300, s_hi = 0;
  for (const auto& q : points) {
    s_lo = std::min(s_lo, q.output_bytes);
    s_hi = std::max(s_hi, q.output_bytes);
  }
  const double line = 1.1 * 14.0 / 520.0 * decades(e_lo, e_hi);  // a label's height, in decades of y
  const double wide = 0.18 * decades(s_lo, s_hi);                 // about a name's width, in decades of x
  std::string labels;
  std::vector<std::pair<double, double>> placed;  // (log x, log y) of the labels so far
  for (size_t k = 0; k < by.size() && k < kLabelledWorst; ++k) {
    const double x = std::log10(by[k]->output_bytes), y0 = std::log10(by[k]->nrmse);
    int down = 0;
    auto clashes = [&](double y) {
      for (const auto& [px, py] : placed)
        if (std::abs(px - x) < wide && std::abs(py - y) < line) return true;
      return false;
    };
    while (down < int(kLabelledWorst) && clashes(y0 - down * line)) ++down;
    placed.push_back({x, y0 - down * line});
    labels += str("set label ", k + 1, " ", gnuplot_text(by[k]->name), " at ", num(by[k]->output_bytes, 10), ",",
                  num(by[k]->nrmse, 8), " left offset character 1.2,", num(-1.1 * down, 3),
                  " font 'Sans,9' tc rgb '#c0504d' front\n");
  }
  // Points shrink as they grow many, so that 1000 stay apart.
  const double ps = points.size() > 300 ? 0.5 : points.size() > 50 ? 0.8 : 1.2;
  std::ostringstream g;
  g << "# facet batch fit summary: size against error per material, and the error's distribution.\n"
    << "if (!exists(\"outfile\")) outfile = " << gnuplot_path(png.filename().string()) << "\n"
    << "set terminal pngcairo size 1400,600 noenhanced font 'Sans,10' background rgb 'white'\n"
    << "set output outfile\nset multiplot layout 1,2 title " << gnuplot_text(title) << "\n"
    << "set grid\nset logscale xy\nset key top left\n"
    << "set xlabel 'compressed size (bytes)'\nset ylabel 'nrmse_cos (validation pairs)'\n"
    << labels
    << "plot " << gnuplot_path(stem + ".dat") << " using 1:3 with points pt 7 ps " << ps
    << " lc rgb '#3b6ea5' title " << gnuplot_text(str(points.size(), " materials")) << ", \\\n     "
    << gnuplot_path(stem + "_worst.dat") << " using 1:2 with points pt 6 ps 1.8 lc rgb '#c0504d' title "
    << gnuplot_text(str("the worst ", std::min(kLabelledWorst, points.size()))) << "\n"
    << "unset label\nunset logscale y\nset yrange [0:1]\nset xlabel 'nrmse_cos'\nset ylabel 'fraction of the materials at or below'\n"
    << "plot " << gnuplot_path(stem + "_cdf.dat") << " using 1:2 with steps lw 2 lc rgb '#3b6ea5' notitle\n"
    << "unset multiplot\n";
  write_text_file_atomic((dir / (stem + ".dat")).string(), all);
  write_text_file_atomic((dir / (stem + "_worst.dat")).string(), worst);
  write_text_file_atomic((dir / (stem + "_cdf.dat")).string(), cdf);
  write_text_file_atomic((dir / (stem + ".gp")).string(), g.str());
  run_gnuplot_to_png((dir / (stem + ".gp")).string(), png_path, "cd " + gnuplot_path(dir.string()));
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
  std::vector<PlotPoint> points;  // the done fits with a ratio and an error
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
      if (ratio > 0 && err > 0) points.push_back({t.name, double(rep.output_bytes), ratio, err});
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
  m += error_distribution_markdown(points);
  // All or nothing: the table, its text and the plot replace the previous ones at once.
  StagedFolder staged(p.summary_dir(), StagedFolder::Others::Drop, p.dir);
  const std::string stem = (fs::path(staged.path()) / "summary").string();
  write_text_file_atomic(stem + ".csv", c);
  write_text_file_atomic(stem + ".md", m);
  if (!points.empty()) write_summary_plot(points, stem + ".png", str("facet batch fit: ", out.done, " of ", st.size(),
                                                                      " materials, preset ", p.preset));
  staged.commit();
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
  StagedFolder staged(p.merged_dir(), StagedFolder::Others::Drop, p.dir);  // the EXR and PNG at once
  render::write_merged_render(m, (fs::path(staged.path()) / "merged").string());
  staged.commit();
  return str("merged ", files.size(), " parts: ", m.mean.width, "×", m.mean.height, ", ", m.spp, " spp (samples ",
             m.meta.at("facet:sample_ranges"), "), ", m.nan_samples, " NaN/Inf samples dropped -> ", p.merged_stem(),
             ".exr and .png");
}

}  // namespace facet::analysis
