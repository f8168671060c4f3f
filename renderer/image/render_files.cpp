// A render's EXR + PNG and its sample ranges (see render_files.h).
#include "renderer/image/render_files.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "brdf/util/atomic_file.h"
#include "brdf/util/error.h"
#include "renderer/image/output_files.h"

namespace facet::render {

std::string format_sample_ranges(std::vector<SampleRange> ranges) {
  std::sort(ranges.begin(), ranges.end(), [](const SampleRange& a, const SampleRange& b) { return a.begin < b.begin; });
  std::vector<SampleRange> joined;
  for (const auto& r : ranges) {
    if (!joined.empty() && r.begin <= joined.back().end) joined.back().end = std::max(joined.back().end, r.end);
    else joined.push_back(r);
  }
  std::string s;
  for (const auto& r : joined) s += (s.empty() ? "" : ",") + std::to_string(r.begin) + "-" + std::to_string(r.end);
  return s;
}

namespace {
/// A non-negative decimal integer spanning exactly [p, end), else -1.
int64_t parse_index(const char* p, const char* end) {
  if (p == end || *p < '0' || *p > '9') return -1;
  errno = 0;
  char* stop = nullptr;
  long long v = std::strtoll(p, &stop, 10);
  return errno == 0 && stop == end ? int64_t(v) : -1;
}
}  // namespace

std::vector<SampleRange> parse_sample_ranges(const std::string& text, const std::string& where) {
  std::vector<SampleRange> out;
  size_t pos = 0;
  while (true) {
    size_t comma = std::min(text.find(',', pos), text.size());
    std::string item = text.substr(pos, comma - pos);
    size_t dash = item.find('-');
    int64_t a = -1, b = -1;
    if (dash != std::string::npos) {
      a = parse_index(item.data(), item.data() + dash);
      b = parse_index(item.data() + dash + 1, item.data() + item.size());
    }
    if (a < 0 || b <= a)
      fail(where, ": '", text, "' is not a list of sample ranges BEGIN-END with BEGIN < END (e.g. 0-8,16-24)");
    out.push_back({a, b});
    if (comma == text.size()) break;
    pos = comma + 1;
  }
  return out;
}

std::string exact_number_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

std::string render_stem(const std::string& path) {
  for (const char* ext : {".exr", ".png"})
    if (path.size() > 4 && path.compare(path.size() - 4, 4, ext) == 0) return path.substr(0, path.size() - 4);
  return path;
}

void check_render_outputs(const std::string& stem_in, const std::string& what) {
  const std::string stem = render_stem(stem_in);
  check_output_path(stem + ".exr", what, true);
  check_output_path(stem + ".png", what, true);
}

void write_render_files(const std::string& stem_in, const Image& mean, const Image& variance,
                        const Image& luminance_variance, const ImageMetadata& meta, float exposure, const std::vector<std::string>& inputs) {
  const std::string stem = render_stem(stem_in);
  // A pair a killed write left half moved is completed first; then the temporaries of writes
  // killed before their commit point are removed (the journal's would be needed).
  finish_render_write(stem);
  remove_stale_temp_files(stem + ".exr");
  remove_stale_temp_files(stem + ".png");
  OutputFiles out;
  for (const auto& in : inputs) out.add_input(in, "an input");
  std::string exr = out.add(stem + ".exr", "the render's EXR", true);
  std::string png = out.add(stem + ".png", "the render's PNG", true);
  std::vector<ExrLayer> layers = {{"", &mean}, {kVarianceLayer, &variance}};
  if (luminance_variance.width > 0) layers.push_back({kVarianceLayer, &luminance_variance, "Y"});
  write_exr_layers(exr, layers, meta);
  write_png_srgb(png, mean, exposure);
  out.commit_journaled(render_journal(stem));
}

std::string render_journal(const std::string& path) {
  const std::filesystem::path stem(render_stem(path));
  std::string name = ".";
  name += stem.filename().string() + ".pair-journal";
  return (stem.parent_path() / name).string();
}

bool finish_render_write(const std::string& path) { return finish_journal(render_journal(path)); }

RenderFile read_render_file(const std::string& path) {
  finish_render_write(path);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, ": no such file");
  RenderFile f;
  f.path = path;
  std::vector<Image> layers;
  try {
    layers = read_exr_channels(path, {{""}, {kVarianceLayer}, {kVarianceLayer, "Y", true}}, &f.meta);
  } catch (const Error& e) {
    throw Error(str(e.what(), " (not a render EXR written by facet render or facet merge)"));
  }
  f.mean = std::move(layers[0]);
  f.variance = std::move(layers[1]);
  f.luminance_variance = std::move(layers[2]);
  return f;
}

}  // namespace facet::render
