// Benchmark of the basis form of decoded RGL tables (RglTables::basis): a corrected fit
// (compress/corrected_fit.h) or a spectral pack (brdf/rgl/spectral_pack.h) decoded band by band
// against the same file held as a spectral basis of rank K — the memory of each, ns per
// evaluation at four wavelengths (one thread, the pairs of bench_fbrdf_eval, best of several
// alternating rounds), and how far the basis form's values are from the band-by-band decode's on
// those pairs: relative RMS of fr over the pairs (every wavelength alike; pairs where the decode
// is 0 left out) and of the luminance (CIE ȳ over the bands), and the largest relative
// difference. A pack's own basis (rank "pack") is exact up to the clamp at 0; a corrected fit's
// decoded spectra are fitted by a basis of each rank asked for. With --measured, each form is
// also scored against the measured file as `facet run --frontier` scores it: nrmse_cos on the
// file's validation pairs (compress/metrics.h), overall and beyond 80°, every band alike.
//
//   bench_basis_form FILE [--ranks 6,8,12,16] [--measured FILE.bsdf] [--pairs N] [--rounds R]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "bench/eval_bench.h"
#include "brdf/rgl/acquisition.h"
#include "brdf/rgl/rgl_brdf.h"
#include "brdf/rgl/spectral_pack.h"
#include "brdf/rgl/tensor_file.h"
#include "brdf/measured_file.h"
#include "compress/compress.h"
#include "compress/corrected_fit.h"
#include "compress/metrics.h"

using namespace facet;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  std::string path, ranks_arg = "6,8,12,16", measured;
  int pairs = 1 << 18, rounds = 3;
  bool usage = false;
  for (int i = 1; i < argc && !usage; ++i) {
    const std::string a = argv[i];
    if (a == "--ranks" && i + 1 < argc) ranks_arg = argv[++i];
    else if (a == "--measured" && i + 1 < argc) measured = argv[++i];
    else if (a == "--pairs" && i + 1 < argc) pairs = std::max(1, std::atoi(argv[++i]));
    else if (a == "--rounds" && i + 1 < argc) rounds = std::max(1, std::atoi(argv[++i]));
    else if (path.empty() && a[0] != '-') path = a;
    else usage = true;
  }
  if (usage || path.empty()) {
    std::fprintf(stderr, "usage: bench_basis_form FILE [--ranks 6,8,12,16] [--measured FILE.bsdf] [--pairs N] [--rounds R]\n");
    return 2;
  }
  std::vector<int> ranks;
  {
    std::stringstream ss(ranks_arg);
    for (std::string r; std::getline(ss, r, ',');) ranks.push_back(std::atoi(r.c_str()));
  }
  struct Entry {
    std::string name;
    std::shared_ptr<RglBrdf> brdf;
    double seconds = 0;
  };
  std::vector<Entry> entries;
  try {
    const TensorFile file(path);
    const bool pack = is_spectral_pack(file);
    if (!pack && !compress::is_corrected_fit(file)) {
      std::fprintf(stderr, "bench_basis_form: %s: neither a corrected fit nor a spectral pack\n", path.c_str());
      return 2;
    }
    auto decode = [&](int rank) {
      const auto t0 = Clock::now();
      RglTables t = pack ? read_spectral_pack(file, {}, rank != 0) : compress::read_corrected_fit(file, {}, rank);
      auto b = std::make_shared<RglBrdf>(std::move(t), path);
      return std::pair{b, std::chrono::duration<double>(Clock::now() - t0).count()};
    };
    auto [full, s0] = decode(0);
    entries.push_back({"band by band", full, s0});
    if (pack) {
      auto [b, s] = decode(1);
      entries.push_back({"pack's basis", b, s});
    } else {
      for (int r : ranks) {
        auto [b, s] = decode(r);
        entries.push_back({"rank " + std::to_string(r), b, s});
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_basis_form: %s\n", e.what());
    return 1;
  }

  const bench::EvalPairs in = bench::random_eval_pairs(size_t(pairs));
  const size_t n = size_t(pairs);
  // The band-by-band decode's values, the reference for the others.
  std::vector<float> ref(n * 4), ref_lum(n);
  const std::vector<float> bands(entries[0].brdf->bands().begin(), entries[0].brdf->bands().end());
  const std::vector<double> ybar = luminance_weights(bands);
  std::vector<float> fb(bands.size());
  for (size_t p = 0; p < n; ++p) {
    entries[0].brdf->eval(in.wi[p], in.wo[p], std::span<const float>(&in.lambda[p * 4], 4), std::span<float>(&ref[p * 4], 4));
    entries[0].brdf->eval_bands(in.wi[p], in.wo[p], fb);
    double l = 0;
    for (size_t b = 0; b < bands.size(); ++b) l += ybar[b] * fb[b];
    ref_lum[p] = float(l);
  }
  std::vector<double> best(entries.size(), 1e30);
  double sink = 0;
  for (int r = 0; r < rounds; ++r)
    for (size_t e = 0; e < entries.size(); ++e) {
      float out[4];
      const auto t0 = Clock::now();
      for (size_t p = 0; p < n; ++p) {
        entries[e].brdf->eval(in.wi[p], in.wo[p], std::span<const float>(&in.lambda[p * 4], 4), out);
        sink += out[0];
      }
      best[e] = std::min(best[e], std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / double(n));
    }
  std::printf("bench_basis_form: %s, %zu bands, %d pairs, 4 wavelengths each, one thread, best of %d (checksum %.3g)\n",
              path.c_str(), bands.size(), pairs, rounds, sink);
  // Against the measured file, on its validation pairs (as facet run's frontier scores them).
  std::vector<std::pair<double, double>> scores(entries.size(), {-1.0, -1.0});
  if (!measured.empty()) {
    try {
      LoadOptions lo;
      lo.lambda_min = bands.front();
      lo.lambda_max = bands.back();
      const BrdfPtr file = load_measured(measured, lo);
      const compress::ValidationSet vs =
          compress::make_validation_set(*file, compress::FitOptions{}.validation_pairs, compress::validation_seed(*file));
      const compress::SampledValues ref_values = compress::sample_values(*file, bands, vs);
      for (size_t e = 0; e < entries.size(); ++e) {
        const compress::BrdfErrors err = compress::brdf_errors(ref_values, *entries[e].brdf, bands, vs);
        scores[e] = {err.overall.nrmse, err.grazing.nrmse};
      }
    } catch (const std::exception& ex) {
      std::fprintf(stderr, "bench_basis_form: %s\n", ex.what());
      return 1;
    }
  }
  std::printf("%-14s %10s %8s %10s %12s %12s %12s%s\n", "form", "memory", "load", "ns/eval", "fr rel rms", "lum rel rms",
              "largest rel", measured.empty() ? "" : "   nrmse_cos (>80°) against the file");
  for (size_t e = 0; e < entries.size(); ++e) {
    double e2 = 0, r2 = 0, l2 = 0, lr2 = 0, worst = 0;
    float out[4];
    for (size_t p = 0; p < n; ++p) {
      entries[e].brdf->eval(in.wi[p], in.wo[p], std::span<const float>(&in.lambda[p * 4], 4), out);
      for (int k = 0; k < 4; ++k) {
        const double a = ref[p * 4 + size_t(k)], d = out[k] - a;
        if (a > 0) {
          e2 += d * d;
          r2 += a * a;
          worst = std::max(worst, std::abs(d) / a);
        }
      }
      entries[e].brdf->eval_bands(in.wi[p], in.wo[p], fb);
      double l = 0;
      for (size_t b = 0; b < bands.size(); ++b) l += ybar[b] * fb[b];
      if (ref_lum[p] > 0) {
        l2 += (l - ref_lum[p]) * (l - ref_lum[p]);
        lr2 += double(ref_lum[p]) * ref_lum[p];
      }
    }
    std::printf("%-14s %8.1f MB %6.2f s %10.1f %12.3g %12.3g %12.3g", entries[e].name.c_str(),
                double(entries[e].brdf->memory_bytes()) / 1e6, entries[e].seconds, best[e],
                r2 > 0 ? std::sqrt(e2 / r2) : 0.0, lr2 > 0 ? std::sqrt(l2 / lr2) : 0.0, worst);
    if (scores[e].first >= 0) std::printf("   %.4f (%.3f)", scores[e].first, scores[e].second);
    std::printf("\n");
  }
  return 0;
}
