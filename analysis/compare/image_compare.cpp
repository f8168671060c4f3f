// Relative-error comparison of two renders (see image_compare.h).
#include "analysis/compare/image_compare.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "brdf/util/error.h"

namespace facet::analysis {

using namespace facet::render;  // the layer below: images, renders, scenes

namespace {

void check_finite(const Image& img, const std::string& name) {
  if (img.width <= 0 || img.height <= 0 || (img.channels != 3 && img.channels != 4) ||
      img.pixels.size() != img.pixel_count() * size_t(img.channels))
    fail(name, ": not a valid RGB(A) image (", img.width, "x", img.height, ", ", img.channels,
         " channels)");
  size_t bad = 0, first = 0;
  for (size_t i = 0; i < img.pixel_count(); ++i) {
    const float* p = &img.pixels[i * img.channels];
    bool ok = true;
    for (int c = 0; c < img.channels; ++c) ok = ok && std::isfinite(p[c]);
    if (!ok && bad++ == 0) first = i;
  }
  if (bad)
    fail(name, ": ", bad, " pixel(s) are NaN or infinite, the first at (x ", first % img.width,
         ", y ", first / img.width, "); a render must not hold NaN or Inf");
}

std::vector<float> luminances(const Image& img) {
  std::vector<float> y(img.pixel_count());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, y.size(), 4096), [&](const auto& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) y[i] = luminance(&img.pixels[i * img.channels]);
  });
  return y;
}

void check_flags(const std::vector<uint8_t>& flags, size_t n, const std::string& name,
                 const Image& ref, const std::string& ref_name) {
  if (flags.size() != n)
    fail(name, ": has ", flags.size(), " pixels, expected one per pixel of ", ref_name, " (",
         ref.width, "x", ref.height, " = ", n, ")");
}

}  // namespace

std::vector<uint8_t> mask_from_image(const Image& m, const std::string& name) {
  check_finite(m, name);
  std::vector<uint8_t> out(m.pixel_count());
  for (size_t i = 0; i < out.size(); ++i) {
    const float* p = &m.pixels[i * m.channels];
    float v = m.channels == 4 ? p[3] : luminance(p);
    out[i] = v >= 0.5f;
  }
  return out;
}

std::vector<uint8_t> grazing_from_cosines(const std::vector<float>& cv, const std::vector<float>& cl,
                                          const std::string& name, double cos_limit) {
  if (cv.size() != cl.size())
    fail(name, ": view cosines (", cv.size(), ") and light cosines (", cl.size(),
         ") differ in number of pixels");
  std::vector<uint8_t> out(cv.size());
  for (size_t i = 0; i < cv.size(); ++i) {
    if (!std::isfinite(cv[i]) || !std::isfinite(cl[i]))
      fail(name, ": cosine of pixel ", i, " is NaN or infinite; write a finite value (e.g. 0) "
           "where a pixel has no hit");
    const bool has_light = cl[i] != 0.f;  // 0: no light sample (see image_compare.h)
    out[i] = std::fabs(cv[i]) < cos_limit || (has_light && std::fabs(cl[i]) < cos_limit);
  }
  return out;
}

std::vector<uint8_t> grazing_from_cosines(const Image& cv, const Image& cl, const std::string& name,
                                          double cos_limit) {
  if (cv.width != cl.width || cv.height != cl.height)
    fail(name, ": view-cosine image ", cv.width, "x", cv.height, " and light-cosine image ",
         cl.width, "x", cl.height, " differ in size");
  std::vector<float> a(cv.pixel_count()), b(cl.pixel_count());
  for (size_t i = 0; i < a.size(); ++i) {
    a[i] = cv.pixels[i * cv.channels];
    b[i] = cl.pixels[i * cl.channels];
  }
  return grazing_from_cosines(a, b, name, cos_limit);
}

std::vector<uint8_t> grazing_from_cosine_image(const Image& c, const std::string& name,
                                               double cos_limit) {
  if (c.channels < 2) fail(name, ": expected view cosines in R and light cosines in G");
  std::vector<float> a(c.pixel_count()), b(c.pixel_count());
  for (size_t i = 0; i < a.size(); ++i) {
    a[i] = c.pixels[i * c.channels];
    b[i] = c.pixels[i * c.channels + 1];
  }
  return grazing_from_cosines(a, b, name, cos_limit);
}

CompareResult compare_images(const Image& ref, const Image& cmp, const CompareOptions& opt,
                             const PixelMasks& masks) {
  const std::string& rn = opt.reference_name;
  const std::string& cn = opt.compressed_name;
  check_finite(ref, rn);
  check_finite(cmp, cn);
  if (ref.width != cmp.width || ref.height != cmp.height)
    fail(cn, ": is ", cmp.width, "x", cmp.height, " but the reference ", rn, " is ", ref.width,
         "x", ref.height, "; the images must have the same size");
  if (opt.floor_absolute < 0.0 || !std::isfinite(opt.floor_absolute))
    fail("absolute floor: expected a positive luminance, got ", opt.floor_absolute);
  if (opt.floor_absolute == 0.0 && (!(opt.floor_fraction > 0.0) || !std::isfinite(opt.floor_fraction)))
    fail("floor: expected a positive fraction of the mean object luminance, got ",
         opt.floor_fraction);

  CompareResult r;
  r.reference_name = rn;
  r.compressed_name = cn;
  r.width = ref.width;
  r.height = ref.height;
  const size_t n = ref.pixel_count();

  if (!masks.object.empty()) {
    check_flags(masks.object, n, masks.object_name, ref, rn);
    r.mask = masks.object;
    r.mask_source = str("mask ", masks.object_name);
  } else if (ref.channels == 4) {
    r.mask.resize(n);
    for (size_t i = 0; i < n; ++i) r.mask[i] = ref.pixels[i * 4 + 3] >= 0.5f;
    r.mask_source = str("alpha of ", rn, " (>= 0.5)");
  } else {
    r.mask.assign(n, 1);
    r.mask_source = "every pixel (no mask, no alpha)";
  }
  size_t count = std::count_if(r.mask.begin(), r.mask.end(), [](uint8_t m) { return m != 0; });
  if (count == 0) fail(r.mask_source, ": selects no pixel; nothing to compare");

  std::vector<float> yr = luminances(ref), yc = luminances(cmp);
  double sum = 0.0, peak = 0.0;
  for (size_t i = 0; i < n; ++i)
    if (r.mask[i]) {
      sum += yr[i];
      peak = std::max(peak, double(yr[i]));
    }
  double mean = sum / double(count);

  if (opt.floor_absolute > 0.0) {
    r.floor = opt.floor_absolute;
    r.floor_rule = str("absolute luminance ", r.floor);
  } else {
    if (!(mean > 0.0))
      fail(rn, ": mean luminance over the ", count, " object pixels is ", mean,
           ", so a floor relative to it is zero; give an absolute floor");
    r.floor = opt.floor_fraction * mean;
    r.floor_rule = str(opt.floor_fraction * 100.0, " % of the mean object luminance ", mean);
  }

  if (opt.psnr_peak == PsnrPeak::one) {
    r.psnr_peak = 1.0;
    r.psnr_peak_rule = "1";
  } else if (peak > 0.0) {
    r.psnr_peak = peak;
    r.psnr_peak_rule = "largest reference luminance over the object pixels";
  } else {
    r.psnr_peak = 1.0;
    r.psnr_peak_rule = "1 (the reference is black over the object pixels)";
  }

  r.relative_error.assign(n, 0.f);
  const double floor = r.floor;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096), [&](const auto& range) {
    for (size_t i = range.begin(); i < range.end(); ++i)
      if (r.mask[i])
        r.relative_error[i] = float(std::fabs(double(yc[i]) - double(yr[i])) / std::max(double(yr[i]), floor));
  });
  // Only a floor absurdly small for the images' range can overflow a float error.
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(r.relative_error[i]))
      fail("floor ", r.floor, " (", r.floor_rule, ") is too small for ", rn, ": the relative error of "
           "pixel (x ", i % r.width, ", y ", i / r.width, ") overflows; give a larger floor");
  r.all = error_stats(r.relative_error, yr, yc, r.mask, r.psnr_peak);

  if (!masks.grazing.empty()) {
    check_flags(masks.grazing, n, masks.grazing_name, ref, rn);
    r.grazing = masks.grazing;
    std::vector<uint8_t> g(n), rest(n);
    for (size_t i = 0; i < n; ++i) {
      g[i] = r.mask[i] && r.grazing[i];
      rest[i] = r.mask[i] && !r.grazing[i];
    }
    r.near_grazing = error_stats(r.relative_error, yr, yc, g, r.psnr_peak);
    r.rest = error_stats(r.relative_error, yr, yc, rest, r.psnr_peak);
  }
  return r;
}

}  // namespace facet::analysis
