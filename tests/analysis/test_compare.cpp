// Image comparison statistics (analysis/compare/image_compare.h, error_stats.h,
// compare_report.h): synthetic images whose relative errors are known in closed form.
#include <catch2/catch.hpp>

#include <cmath>
#include <nlohmann/json.hpp>

#include "brdf/util/error.h"
#include "analysis/compare/compare_report.h"
#include "analysis/compare/image_compare.h"

using namespace facet;
using namespace facet::analysis;
using namespace facet::render;

namespace {

// A shaded disk: luminance from 0.2 to 1.2 across the image, alpha 1 inside a disk of radius
// 0.4 w, 0 outside; coloured (r, g, b differ) so luminance weighting matters.
Image shaded_disk(int w, int h) {
  Image img(w, h, 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = img.at(x, y);
      float s = 0.2f + 1.0f * (x + 0.5f * y) / (w + 0.5f * h);
      p[0] = 0.9f * s, p[1] = 1.0f * s, p[2] = 1.3f * s;
      float dx = x + 0.5f - w / 2.f, dy = y + 0.5f - h / 2.f;
      p[3] = dx * dx + dy * dy < 0.16f * w * w ? 1.f : 0.f;
    }
  return img;
}

Image scaled(const Image& a, float k) {
  Image b = a;
  for (size_t i = 0; i < b.pixel_count(); ++i)
    for (int c = 0; c < 3; ++c) b.pixels[i * b.channels + c] *= k;
  return b;
}

Image grey(int w, int h, float v) {
  Image img(w, h, 3);
  std::fill(img.pixels.begin(), img.pixels.end(), v);
  return img;
}

// Luminance is computed in float: |Y(kA) - k Y(A)| / Y(A) is a few float ulps (≈ 1e-7), so
// relative errors and ratios built from it agree with the closed form to 1e-5.
constexpr double kTol = 1e-5;

}  // namespace

TEST_CASE("B = A (1 + e) gives relative error e at every object pixel", "[compare]") {
  Image a = shaded_disk(64, 48);
  Image b = scaled(a, 1.1f);
  CompareResult r = compare_images(a, b);
  double e = 0.1;
  CHECK(r.all.mean == Approx(e).epsilon(kTol));
  CHECK(r.all.median == Approx(e).epsilon(kTol));
  CHECK(r.all.p95 == Approx(e).epsilon(kTol));
  CHECK(r.all.p99 == Approx(e).epsilon(kTol));
  CHECK(r.all.max == Approx(e).epsilon(kTol));
  CHECK(r.all.relative_rmse == Approx(e).epsilon(kTol));
  // RMSE = e · sqrt(mean(Yr²)), PSNR = 10 log10(max Yr² / MSE), over the disk (the alpha mask).
  double sum2 = 0, peak = 0, sum = 0;
  size_t n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      if (a.at(x, y)[3] >= 0.5f) {
        double yl = 0.2126 * a.at(x, y)[0] + 0.7152 * a.at(x, y)[1] + 0.0722 * a.at(x, y)[2];
        sum2 += yl * yl, sum += yl, peak = std::max(peak, yl), ++n;
      }
  REQUIRE(n > 100);
  CHECK(r.all.count == n);
  CHECK(r.mask_source.find("alpha") != std::string::npos);
  CHECK(r.all.mean_reference == Approx(sum / n).epsilon(kTol));
  double rmse = e * std::sqrt(sum2 / n);
  CHECK(r.all.rmse == Approx(rmse).epsilon(kTol));
  CHECK(r.psnr_peak == Approx(peak).epsilon(kTol));
  CHECK(r.all.psnr_db == Approx(10 * std::log10(peak * peak / (rmse * rmse))).epsilon(kTol));
  CHECK(r.floor == Approx(0.05 * sum / n).epsilon(kTol));
  // Outside the mask the error image is 0 and does not count.
  CHECK(r.relative_error[0] == 0.f);
  CHECK(r.mask[0] == 0);
}

TEST_CASE("the mask decides which pixels count", "[compare]") {
  Image a = shaded_disk(40, 40);
  Image b = scaled(a, 1.05f);
  // Background pixels of B way off: must not change anything while the alpha mask holds.
  for (size_t i = 0; i < b.pixel_count(); ++i)
    if (a.pixels[i * 4 + 3] < 0.5f) b.pixels[i * 4] = 50.f;
  CompareResult with_alpha = compare_images(a, b);
  CHECK(with_alpha.all.max == Approx(0.05).epsilon(kTol));

  SECTION("no alpha, no mask: every pixel counts") {
    Image a3(40, 40, 3), b3(40, 40, 3);
    for (size_t i = 0; i < a.pixel_count(); ++i)
      for (int c = 0; c < 3; ++c) a3.pixels[i * 3 + c] = a.pixels[i * 4 + c], b3.pixels[i * 3 + c] = b.pixels[i * 4 + c];
    CompareResult all = compare_images(a3, b3);
    CHECK(all.all.count == 1600);
    CHECK(all.all.max > 10.0);
  }
  SECTION("an explicit mask overrides the alpha") {
    PixelMasks m;
    m.object.assign(a.pixel_count(), 0);
    m.object[20 * 40 + 20] = 1;  // one object pixel
    m.object[0] = 1;             // and one background pixel where B is off
    CompareResult r = compare_images(a, b, {}, m);
    CHECK(r.all.count == 2);
    CHECK(r.all.max > 10.0);
    CHECK(r.mask_source.find("mask") != std::string::npos);
  }
  SECTION("a mask image: alpha if it has one, else luminance >= 0.5") {
    std::vector<uint8_t> from_alpha = mask_from_image(a, "m.exr");
    CHECK(std::equal(from_alpha.begin(), from_alpha.end(), with_alpha.mask.begin()));
    Image g = grey(2, 1, 0.49f);
    g.pixels[3] = g.pixels[4] = g.pixels[5] = 0.5f;
    CHECK(mask_from_image(g, "g.exr") == std::vector<uint8_t>{0, 1});
  }
}

TEST_CASE("dark pixels are measured against the floor", "[compare]") {
  // Left half luminance 1, right half 0.001; B = A + 0.01 everywhere.
  Image a = grey(10, 4, 1.f);
  for (int y = 0; y < 4; ++y)
    for (int x = 5; x < 10; ++x) a.at(x, y)[0] = a.at(x, y)[1] = a.at(x, y)[2] = 0.001f;
  Image b = a;
  for (float& v : b.pixels) v += 0.01f;
  CompareResult r = compare_images(a, b);
  double floor = 0.05 * (1.0 + 0.001) / 2;  // 5 % of the mean object luminance
  CHECK(r.floor == Approx(floor).epsilon(kTol));
  CHECK(r.relative_error[0] == Approx(0.01).epsilon(1e-4));          // above the floor: / Yr
  CHECK(r.relative_error[9] == Approx(0.01 / floor).epsilon(1e-4));  // below it: / floor
  CHECK(r.all.mean == Approx((0.01 + 0.01 / floor) / 2).epsilon(1e-4));

  CompareOptions abs;
  abs.floor_absolute = 0.1;
  CompareResult r2 = compare_images(a, b, abs);
  CHECK(r2.floor == 0.1);
  CHECK(r2.relative_error[9] == Approx(0.1).epsilon(1e-4));
  CompareOptions frac;
  frac.floor_fraction = 0.5;  // floor 0.25: the bright pixels stay above it
  CompareResult r3 = compare_images(a, b, frac);
  CHECK(r3.relative_error[0] == Approx(0.01).epsilon(1e-4));
  CHECK(r3.relative_error[9] == Approx(0.01 / 0.25025).epsilon(1e-4));
}

TEST_CASE("percentiles follow linear interpolation between closest ranks", "[compare]") {
  CHECK(percentile_sorted({1.f, 2.f, 3.f, 4.f}, 0.5) == Approx(2.5));
  CHECK(percentile_sorted({1.f, 2.f, 3.f, 4.f}, 0.95) == Approx(3.85));
  CHECK(percentile_sorted({7.f}, 0.99) == 7.0);
  // 101 pixels with errors 0, 0.01, ..., 1 in shuffled order (37 is coprime to 101).
  Image a = grey(101, 1, 1.f), b = grey(101, 1, 1.f);
  for (int i = 0; i < 101; ++i) {
    float e = float((i * 37) % 101) / 100.f;
    for (int c = 0; c < 3; ++c) b.at(i, 0)[c] = 1.f + e;
  }
  CompareResult r = compare_images(a, b);
  CHECK(r.all.median == Approx(0.50).margin(1e-6));
  CHECK(r.all.p95 == Approx(0.95).margin(1e-6));
  CHECK(r.all.p99 == Approx(0.99).margin(1e-6));
  CHECK(r.all.max == Approx(1.00).margin(1e-6));
  CHECK(r.all.mean == Approx(0.50).margin(1e-6));
  // sqrt(mean(e²)) with e = k/100: sum k² = 100·101·201/6.
  CHECK(r.all.relative_rmse == Approx(std::sqrt(100.0 * 101 * 201 / 6 / 101) / 100).epsilon(1e-6));
}

TEST_CASE("PSNR = 10 log10(peak² / MSE) with peak = max reference luminance, or 1", "[compare]") {
  Image a = grey(8, 8, 0.5f);
  for (int c = 0; c < 3; ++c) a.at(3, 3)[c] = 0.8f;
  Image b = a;
  for (float& v : b.pixels) v += 0.01f;  // MSE = 1e-4 on luminance
  CompareResult r = compare_images(a, b);
  CHECK(r.psnr_peak == Approx(0.8));
  CHECK(r.all.rmse == Approx(0.01).epsilon(1e-4));
  CHECK(r.all.psnr_db == Approx(10 * std::log10(0.64 / 1e-4)).epsilon(1e-4));
  CompareOptions one;
  one.psnr_peak = PsnrPeak::one;
  CHECK(compare_images(a, b, one).all.psnr_db == Approx(40.0).epsilon(1e-4));
  CompareResult same = compare_images(a, a);
  CHECK(std::isinf(same.all.psnr_db));
  CHECK(same.all.max == 0.0);
  nlohmann::json j = same.all;
  CHECK(j["psnr_db"].is_null());
}

TEST_CASE("statistics split near grazing vs the rest", "[compare]") {
  // 20 × 10, top half near grazing with error 0.2, bottom half with error 0.05.
  Image a = grey(20, 10, 0.7f), b = a;
  std::vector<float> cv(200, 0.9f), cl(200, -0.95f);  // a back-face light cosine: |.| counts
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 20; ++x) {
      float e = y < 5 ? 0.2f : 0.05f;
      for (int c = 0; c < 3; ++c) b.at(x, y)[c] = 0.7f * (1 + e);
      if (y < 5) (x % 2 ? cv : cl)[y * 20 + x] = std::cos(85.f * 3.14159265f / 180.f);
    }
  PixelMasks m;
  m.grazing = grazing_from_cosines(cv, cl);
  CompareResult r = compare_images(a, b, {}, m);
  REQUIRE(r.near_grazing);
  REQUIRE(r.rest);
  CHECK(r.near_grazing->count == 100);
  CHECK(r.rest->count == 100);
  CHECK(r.near_grazing->mean == Approx(0.2).epsilon(kTol));
  CHECK(r.rest->p99 == Approx(0.05).epsilon(kTol));
  CHECK(r.all.mean == Approx(0.125).epsilon(kTol));
  // The threshold is cos 80°: 79° is not grazing, 81° is.
  auto flag = [](float deg) {
    float c = std::cos(deg * 3.14159265f / 180.f);
    return grazing_from_cosines(std::vector<float>{c}, std::vector<float>{1.f})[0];
  };
  CHECK(flag(79.f) == 0);
  CHECK(flag(81.f) == 1);
  // One image: R = view cosine, G = light cosine.
  Image cos_img(2, 1, 3);
  cos_img.at(0, 0)[0] = 1.f, cos_img.at(0, 0)[1] = 0.1f;
  cos_img.at(1, 0)[0] = 0.5f, cos_img.at(1, 0)[1] = 0.5f;
  CHECK(grazing_from_cosine_image(cos_img, "c.exr") == std::vector<uint8_t>{1, 0});
}

TEST_CASE("bad inputs are errors naming the image or the argument", "[compare]") {
  Image a = grey(8, 6, 0.5f);
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  CompareOptions named;
  named.reference_name = "ref.exr";
  named.compressed_name = "cmp.exr";
  CHECK_THAT(message([&] { compare_images(a, grey(8, 5, 0.5f), named); }),
             Catch::Contains("cmp.exr") && Catch::Contains("8x5") && Catch::Contains("ref.exr"));
  Image nan_img = a;
  nan_img.at(3, 2)[1] = std::nanf("");
  CHECK_THAT(message([&] { compare_images(a, nan_img, named); }),
             Catch::Contains("cmp.exr") && Catch::Contains("x 3, y 2"));
  Image inf_img = a;
  inf_img.at(0, 5)[0] = INFINITY;
  CHECK_THAT(message([&] { compare_images(inf_img, a, named); }), Catch::Contains("ref.exr"));
  PixelMasks empty;
  empty.object.assign(48, 0);
  empty.object_name = "m.exr";
  CHECK_THAT(message([&] { compare_images(a, a, named, empty); }),
             Catch::Contains("m.exr") && Catch::Contains("no pixel"));
  PixelMasks wrong;
  wrong.object.assign(47, 1);
  wrong.object_name = "m.exr";
  CHECK_THAT(message([&] { compare_images(a, a, named, wrong); }),
             Catch::Contains("m.exr") && Catch::Contains("47"));
  PixelMasks graz;
  graz.grazing.assign(12, 1);
  graz.grazing_name = "cos.exr";
  CHECK_THAT(message([&] { compare_images(a, a, named, graz); }), Catch::Contains("cos.exr"));
  CHECK_THAT(message([&] { compare_images(grey(8, 6, 0.f), a, named); }),
             Catch::Contains("ref.exr") && Catch::Contains("absolute floor"));
  CompareOptions black = named;
  black.floor_absolute = 0.01;  // a black reference is fine with an absolute floor
  CHECK(compare_images(grey(8, 6, 0.f), a, black).all.mean == Approx(50.0).epsilon(kTol));
  CompareOptions tiny = named;
  tiny.floor_absolute = 1e-40;  // 0.5 / 1e-40 does not fit a float
  CHECK_THAT(message([&] { compare_images(grey(8, 6, 0.f), a, tiny); }),
             Catch::Contains("too small") && Catch::Contains("ref.exr"));
  CompareOptions zero = named;
  zero.floor_fraction = 0.0;
  CHECK_THAT(message([&] { compare_images(a, a, zero); }), Catch::Contains("floor"));
  CHECK_THAT(message([&] {
               grazing_from_cosines(std::vector<float>{0.5f, std::nanf("")},
                                    std::vector<float>{0.5f, 0.5f}, "cos.exr");
             }),
             Catch::Contains("cos.exr") && Catch::Contains("pixel 1"));
  CHECK_THROWS_AS(grazing_from_cosines(std::vector<float>{1.f}, std::vector<float>{}), Error);
  CHECK_THROWS_AS(compare_images(Image(), Image()), Error);
}

TEST_CASE("JSON and markdown carry the statistics", "[compare]") {
  Image a = grey(4, 4, 0.5f), b = scaled(a, 1.2f);
  PixelMasks m;
  m.grazing.assign(16, 0);
  m.grazing[0] = 1;
  CompareOptions o;
  o.reference_name = "ref.exr";
  CompareResult r = compare_images(a, b, o, m);
  nlohmann::json j = r;
  CHECK(j["reference"] == "ref.exr");
  CHECK(j["object"]["count"] == 16);
  CHECK(j["object"]["p95"].get<double>() == Approx(0.2).epsilon(kTol));
  CHECK(j["near_grazing"]["count"] == 1);
  CHECK(j["rest"]["count"] == 15);
  CHECK(j["floor"]["luminance"].get<double>() == Approx(0.025).epsilon(kTol));
  std::string md = markdown_table(r);
  CHECK_THAT(md, Catch::Contains("| object | 16 | 20.00 % |"));
  CHECK_THAT(md, Catch::Contains("| near grazing | 1 |"));
  CHECK_THAT(md, Catch::Contains("| rest | 15 |"));
  // An empty split (no grazing pixel on the object) is a row of dashes, not NaN.
  m.grazing.assign(16, 0);
  CompareResult none = compare_images(a, b, o, m);
  CHECK(none.near_grazing->count == 0);
  CHECK_THAT(markdown_table(none), Catch::Contains("| near grazing | 0 | – |"));
  CHECK_THAT(describe_method(none), Catch::Contains("5 % of the mean"));
}
