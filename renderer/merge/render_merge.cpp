// Checking and pooling the parts of a render split by sample ranges (see render_merge.h).
#include "renderer/merge/render_merge.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "brdf/util/error.h"

namespace facet::render {

namespace {

/// The keys every part of one render must share.
const char* const kSharedKeys[] = {"facet:scene", "facet:scene_hash", "facet:seed", "facet:lambda_range_nm", "facet:materials",
                                   "facet:exposure"};

const std::string& need(const RenderPart& p, const std::string& key) {
  auto it = p.meta.find(key);
  if (it == p.meta.end())
    fail(p.path, ": no metadata key ", key, " (not a render EXR written by facet render or facet merge)");
  return it->second;
}

/// A decimal integer ≥ lo spanning the whole value, else an error naming the file and key.
int64_t need_integer(const RenderPart& p, const std::string& key, int64_t lo) {
  const std::string& v = need(p, key);
  errno = 0;
  char* end = nullptr;
  long long x = v.empty() || v[0] == '-' || v[0] == '+' || v[0] == ' ' ? lo - 1 : std::strtoll(v.c_str(), &end, 10);
  if (errno != 0 || end != v.c_str() + v.size() || x < lo)
    fail(p.path, ": metadata ", key, " is '", v, "', expected an integer ≥ ", lo);
  return x;
}

/// Optional statistics (time, rays): false when absent or unreadable.
bool optional_number(const RenderPart& p, const std::string& key, double& x) {
  auto it = p.meta.find(key);
  if (it == p.meta.end() || it->second.empty()) return false;
  char* end = nullptr;
  x = std::strtod(it->second.c_str(), &end);
  return end == it->second.c_str() + it->second.size() && std::isfinite(x) && x >= 0;
}
bool optional_count(const RenderPart& p, const std::string& key, uint64_t& x) {
  auto it = p.meta.find(key);
  if (it == p.meta.end() || it->second.empty() || it->second[0] < '0' || it->second[0] > '9') return false;
  errno = 0;
  char* end = nullptr;
  x = std::strtoull(it->second.c_str(), &end, 10);
  return errno == 0 && end == it->second.c_str() + it->second.size();
}

std::string range_text(const SampleRange& r) { return str("[", r.begin, ", ", r.end, ")"); }

}  // namespace

RenderPart read_render_part(const std::string& path) {
  finish_render_write(path);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, ": no such file");
  ImageHeader h = read_image_header(path);
  RenderPart p;
  p.path = path;
  p.width = h.width;
  p.height = h.height;
  p.meta = std::move(h.meta);
  for (const char* c : {"R", "G", "B", "variance.R", "variance.G", "variance.B"})
    if (std::find(h.channels.begin(), h.channels.end(), c) == h.channels.end())
      fail(path, ": no channel ", c, " (not a render EXR written by facet render or facet merge)");
  p.has_luminance_variance = std::find(h.channels.begin(), h.channels.end(), "variance.Y") != h.channels.end();
  p.spp = need_integer(p, "facet:spp", 1);
  p.ranges = parse_sample_ranges(need(p, "facet:sample_ranges"), path + ": metadata facet:sample_ranges");
  int64_t held = 0;
  for (const auto& r : p.ranges) held += r.end - r.begin;
  if (held != p.spp)
    fail(path, ": metadata facet:sample_ranges '", need(p, "facet:sample_ranges"), "' holds ", held,
         " samples but facet:spp is ", p.spp);
  std::sort(p.ranges.begin(), p.ranges.end(), [](const SampleRange& a, const SampleRange& b) { return a.begin < b.begin; });
  need_integer(p, "facet:nan_samples", 0);
  for (const char* key : kSharedKeys) need(p, key);
  char* end = nullptr;
  const std::string& e = need(p, "facet:exposure");
  float x = std::strtof(e.c_str(), &end);
  if (e.empty() || end != e.c_str() + e.size() || !std::isfinite(x))
    fail(path, ": metadata facet:exposure is '", e, "', expected a number (stops)");
  return p;
}

void check_render_parts(const std::vector<RenderPart>& parts) {
  if (parts.empty()) fail("merge: no render files given");
  const RenderPart& first = parts[0];
  for (const auto& p : parts) {
    if (p.width != first.width || p.height != first.height)
      fail(p.path, ": resolution ", p.width, "×", p.height, " differs from ", first.path, "'s ", first.width, "×",
           first.height, " (parts of one render must share it)");
    for (const char* key : kSharedKeys)
      if (need(p, key) != need(first, key))
        fail(p.path, ": metadata ", key, " is '", need(p, key), "' but ", first.path, " has '", need(first, key),
             "' (parts of one render must share it)");
  }
  // Disjoint ranges: sorted by first index, each must start at or after the furthest end so far.
  struct Owned {
    SampleRange r;
    size_t part;
  };
  std::vector<Owned> all;
  for (size_t i = 0; i < parts.size(); ++i)
    for (const auto& r : parts[i].ranges) all.push_back({r, i});
  std::sort(all.begin(), all.end(), [](const Owned& a, const Owned& b) {
    return a.r.begin != b.r.begin ? a.r.begin < b.r.begin : a.part < b.part;
  });
  for (size_t k = 1, furthest = 0; k < all.size(); ++k) {
    if (all[k].r.begin < all[furthest].r.end) {
      const Owned &a = all[furthest], &b = all[k];
      if (a.part == b.part)
        fail(parts[a.part].path, ": its sample ranges ", range_text(a.r), " and ", range_text(b.r), " overlap");
      fail(parts[a.part].path, " and ", parts[b.part].path, " overlap: samples ", range_text(a.r), " and ",
           range_text(b.r), " (each part must render a sample range of its own: --first-sample)");
    }
    if (all[k].r.end > all[furthest].r.end) furthest = k;
  }
}

MergedRender merge_render_files(const std::vector<std::string>& paths) {
  std::vector<RenderPart> parts;
  for (const auto& path : paths) parts.push_back(read_render_part(path));
  check_render_parts(parts);
  std::stable_sort(parts.begin(), parts.end(),
                   [](const RenderPart& a, const RenderPart& b) { return a.ranges[0].begin < b.ranges[0].begin; });

  const int w = parts[0].width, h = parts[0].height;
  const size_t values = size_t(w) * h * 3;
  std::vector<double> mean(values, 0.0), m2(values, 0.0);
  // Luminance: its mean is that of the RGB means (Y is linear); its M2 is pooled alike.
  const bool with_y = std::all_of(parts.begin(), parts.end(), [](const RenderPart& p) { return p.has_luminance_variance; });
  const size_t pixels = size_t(w) * h;
  std::vector<double> ymean(with_y ? pixels : 0, 0.0), ym2(with_y ? pixels : 0, 0.0);
  double n = 0;
  for (const auto& part : parts) {
    RenderFile f = read_render_file(part.path);
    if (f.mean.width != w || f.mean.height != h) fail(part.path, ": changed while being merged");
    for (size_t i = 0; i < values; ++i) {
      float m = f.mean.pixels[i], v = f.variance.pixels[i];
      if (!std::isfinite(m) || !std::isfinite(v) || v < 0.f) {
        size_t p = i / 3;
        fail(part.path, ": pixel (", p % w, ", ", p / w, ") channel ", "RGB"[i % 3], " has mean ", m,
             " and variance ", v, " (expected finite values and a variance ≥ 0)");
      }
    }
    if (with_y)
      for (size_t p = 0; p < pixels; ++p) {
        float v = f.luminance_variance.pixels[p];
        if (!std::isfinite(v) || v < 0.f)
          fail(part.path, ": pixel (", p % w, ", ", p / w, ") channel variance.Y is ", v,
               " (expected a finite variance ≥ 0)");
      }
    const double nb = double(part.spp);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, values, 4096), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) {
        Moments m = pool({n, mean[i], m2[i]}, {nb, f.mean.pixels[i], (nb - 1) * double(f.variance.pixels[i])});
        mean[i] = m.mean;
        m2[i] = m.m2;
      }
    });
    for (size_t p = 0; p < ymean.size(); ++p) {
      Moments m = pool({n, ymean[p], ym2[p]},
                       {nb, luminance_of(&f.mean.pixels[3 * p]), (nb - 1) * double(f.luminance_variance.pixels[p])});
      ymean[p] = m.mean;
      ym2[p] = m.m2;
    }
    n += nb;
  }

  MergedRender out;
  out.parts = paths;
  out.mean = Image(w, h, 3);
  out.variance = Image(w, h, 3);
  for (size_t i = 0; i < values; ++i) {
    out.mean.pixels[i] = float(mean[i]);
    out.variance.pixels[i] = n > 1 ? float(m2[i] / (n - 1)) : 0.f;
  }
  if (with_y) {
    out.luminance_variance = Image(w, h, 1);
    for (size_t p = 0; p < pixels; ++p) out.luminance_variance.pixels[p] = n > 1 ? float(ym2[p] / (n - 1)) : 0.f;
  }
  double seconds = 0;
  uint64_t rays = 0;
  bool have_time = true, have_rays = true;
  for (const auto& p : parts) {
    out.spp += p.spp;
    out.nan_samples += uint64_t(need_integer(p, "facet:nan_samples", 0));
    out.ranges.insert(out.ranges.end(), p.ranges.begin(), p.ranges.end());
    double t = 0;
    uint64_t r = 0;
    have_time = have_time && optional_number(p, "facet:time_s", t);
    have_rays = have_rays && optional_count(p, "facet:rays", r);
    seconds += t;
    rays += r;
  }
  out.exposure = std::strtof(need(parts[0], "facet:exposure").c_str(), nullptr);
  for (const char* key : kSharedKeys) out.meta[key] = need(parts[0], key);
  out.meta["facet:spp"] = std::to_string(out.spp);
  out.meta["facet:first_sample"] = std::to_string(parts[0].ranges[0].begin);
  out.meta["facet:sample_ranges"] = format_sample_ranges(out.ranges);
  out.meta["facet:nan_samples"] = std::to_string(out.nan_samples);
  out.meta["facet:merged_parts"] = std::to_string(parts.size());
  if (have_time) out.meta["facet:time_s"] = exact_number_text(seconds);  // the parts' render time, summed
  if (have_rays) out.meta["facet:rays"] = std::to_string(rays);
  if (have_time && have_rays && seconds > 0) out.meta["facet:rays_per_s"] = exact_number_text(double(rays) / seconds);
  return out;
}

void write_merged_render(const MergedRender& m, const std::string& stem) {
  write_render_files(stem, m.mean, m.variance, m.luminance_variance, m.meta, m.exposure, m.parts);
}

}  // namespace facet::render
