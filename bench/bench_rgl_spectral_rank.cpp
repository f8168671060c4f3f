// What an RGL file costs and keeps when re-encoded in its own parameterisation (Dupuy & Jakob
// 2018; REFERENCES.md §1): the spectra at the file's own incidence nodes and warped outgoing
// nodes, reduced to a rank-K spectral basis with f16 coefficients. Issue 20's measurement of
// where the factored model's error floor lies: a residual table on facet's (θh, φh, θd, φd)
// grid exact on its nodes still left the Morpho image 5.6 % off the file, so the error left is
// the file's interpolant between its incidences; this measures what holding that interpolant
// (every table but the spectra kept as they are) would give at each rank and size.
//
// The basis is the top-K right singular vectors of the spectra rows (one per incidence and
// outgoing node) scaled to unit norm, so that dim rows count as much as the peak (the image
// error is relative); a row's coefficients are its projection, rounded to f16 (one scale per
// incidence and basis vector); the reconstruction is clamped at 0 and the luminance table
// (the sampler's) recomputed from it with the CIE ȳ weights of the acquisition. The vndf is
// kept as the file has it: facet's acquisition and the RGL pipeline compute it from the ndf
// and σ, so a re-encoding would recompute it at load and not store it.
//
// With `cie`, the basis is fitted in the norm the image sees: each band weighted by
// (x̄ + ȳ + z̄)·D65·Δλ (floored at 1 % of the largest), so that bands the eye barely sees take
// few basis vectors.
//
// Usage: bench_rgl_spectral_rank IN.bsdf OUT_PREFIX K[,K...] [flat|cie] [LAMBDA_MIN LAMBDA_MAX]
// writes OUT_PREFIX.kK.bsdf for each K and prints its size as stored, its ratio to the input
// file and the spectra's relative RMS error (per row, over the rows). Render each against the
// input (another seed) and `facet compare --bias-map ... --json` for the image error.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "brdf/rgl/rgl_tables.h"
#include "brdf/rgl/tensor_file.h"
#include "compress/half.h"
#include "renderer/spectrum/cie.h"
#include "brdf/rgl/acquisition.h"

using namespace facet;

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s IN.bsdf OUT_PREFIX K[,K...] [LAMBDA_MIN LAMBDA_MAX]\n", argv[0]);
    return 2;
  }
  try {
    LoadOptions lo;
    const std::string norm = argc > 4 ? argv[4] : "flat";
    if (norm != "flat" && norm != "cie") throw std::runtime_error("norm must be flat or cie: " + norm);
    lo.lambda_min = argc > 6 ? std::stof(argv[5]) : 360.f;
    lo.lambda_max = argc > 6 ? std::stof(argv[6]) : 830.f;
    TensorFile file(argv[1]);
    const RglTables in = read_rgl_tables(file, lo);
    if (in.rgb) throw std::runtime_error("spectral files only");
    std::vector<int> ranks;
    {
      std::stringstream ss(argv[3]);
      std::string item;
      while (std::getline(ss, item, ',')) ranks.push_back(std::stoi(item));
    }
    const size_t slices = in.n_phi() * in.n_theta(), nb = in.n_bands(), nn = size_t(in.n) * in.n;
    const size_t rows = slices * nn;
    auto value = [&](size_t row, size_t b) { return in.values[(row / nn) * nb * nn + b * nn + row % nn]; };
    // Band weights of the norm (1, or what the eye sees of each band under D65).
    Eigen::VectorXd sw = Eigen::VectorXd::Ones(nb);
    if (norm == "cie") {
      double top = 0;
      for (size_t k = 0; k < nb; ++k) {
        const render::cie::Xyz c = render::cie::cmf(in.wavelengths[k]);
        const double lo_w = k > 0 ? 0.5 * (in.wavelengths[k] - in.wavelengths[k - 1]) : 0.0;
        const double hi_w = k + 1 < nb ? 0.5 * (in.wavelengths[k + 1] - in.wavelengths[k]) : 0.0;
        sw[k] = (c.x + c.y + c.z) * render::cie::d65(in.wavelengths[k]) * (lo_w + hi_w);
        top = std::max(top, sw[k]);
      }
      for (size_t k = 0; k < nb; ++k) sw[k] = std::sqrt(std::max(sw[k], 0.01 * top));
    }
    // Gram matrix of the unit-norm rows (in the weighted norm).
    Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(nb, nb);
    Eigen::VectorXd r(nb);
    for (size_t row = 0; row < rows; ++row) {
      for (size_t b = 0; b < nb; ++b) r[b] = value(row, b) * sw[b];
      double n2 = r.squaredNorm();
      if (n2 > 0) gram.noalias() += r * r.transpose() / n2;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
    // CIE ȳ weights of the held bands (the acquisition's luminance).
    std::vector<double> ybar(nb);
    double total = 0;
    for (size_t k = 0; k < nb; ++k) {
      double lo_w = k > 0 ? 0.5 * (in.wavelengths[k] - in.wavelengths[k - 1]) : 0.0;
      double hi_w = k + 1 < nb ? 0.5 * (in.wavelengths[k + 1] - in.wavelengths[k]) : 0.0;
      ybar[k] = cie_y_bar(in.wavelengths[k]) * (lo_w + hi_w);
      total += ybar[k];
    }
    for (double& y : ybar) y /= total;
    const double in_bytes = double(file.file_size());
    std::printf("%s: %zu incidences x %u x %u outgoing nodes x %zu bands (%.1f - %.1f nm), %.1f MB\n", argv[1],
                slices, in.n, in.n, nb, in.wavelengths.front(), in.wavelengths.back(), in_bytes / 1e6);
    // Like for like: the input's bytes for the bands held (as facet's frontier counts them).
    const double like_bytes = in_bytes * double(nb) / double(in.file_band_count);
    std::printf("%6s %12s %10s %10s %14s %14s\n", "rank", "bytes", "ratio", "like4like", "rel RMS rows",
                "p99 rel row");
    for (int K : ranks) {
      if (K < 1 || size_t(K) > nb) throw std::runtime_error("rank out of range");
      Eigen::MatrixXd B(nb, K);  // the top-K eigenvectors (in the weighted space)
      for (int k = 0; k < K; ++k) B.col(k) = eig.eigenvectors().col(int(nb) - 1 - k);
      // The stored basis, in band units: the weighted vectors divided by the weights.
      Eigen::MatrixXf Bf = (sw.cwiseInverse().asDiagonal() * B).cast<float>();
      RglTables out = in;  // written with the bands held only
      out.file_band_count = uint32_t(nb);
      out.first_band = 0;
      std::vector<float> coeff(nn);
      std::vector<double> rel;
      rel.reserve(rows);
      std::vector<float> c(size_t(K) * nn);
      for (size_t s = 0; s < slices; ++s) {
        // Coefficients of this incidence's rows, f16 with one scale per basis vector.
        for (size_t j = 0; j < nn; ++j) {
          for (size_t b = 0; b < nb; ++b) r[b] = value(s * nn + j, b) * sw[b];
          Eigen::VectorXd p = B.transpose() * r;
          for (int k = 0; k < K; ++k) c[size_t(k) * nn + j] = float(p[k]);
        }
        for (int k = 0; k < K; ++k) {
          std::copy(c.begin() + size_t(k) * nn, c.begin() + size_t(k + 1) * nn, coeff.begin());
          compress::quantise_half(coeff);
          std::copy(coeff.begin(), coeff.end(), c.begin() + size_t(k) * nn);
        }
        for (size_t j = 0; j < nn; ++j) {
          double err2 = 0, ref2 = 0, lum = 0;
          for (size_t b = 0; b < nb; ++b) {
            float v = 0;
            for (int k = 0; k < K; ++k) v += Bf(b, k) * c[size_t(k) * nn + j];
            v = std::max(v, 0.f);
            const float d = value(s * nn + j, b);
            out.values[s * nb * nn + b * nn + j] = v;
            err2 += double(v - d) * (v - d);
            ref2 += double(d) * d;
            lum += ybar[b] * v;
          }
          out.luminance[s * nn + j] = float(lum);
          if (ref2 > 0) rel.push_back(std::sqrt(err2 / ref2));
        }
      }
      double sum2 = 0;
      for (double e : rel) sum2 += e * e;
      std::sort(rel.begin(), rel.end());
      const double p99 = rel.empty() ? 0 : rel[size_t(0.99 * double(rel.size() - 1))];
      // Stored: f16 coefficients, the f32 basis, ndf and σ in f16, the incidence grid and bands.
      const double bytes = double(K) * double(rows) * 2 + double(K) * nb * 4 +
                           2.0 * (in.ndf.size() + in.sigma.size()) +
                           4.0 * (in.phi_i.size() + in.theta_i.size() + nb) + 64;
      const std::string path = std::string(argv[2]) + ".k" + std::to_string(K) + ".bsdf";
      write_rgl_file(path, out);
      std::printf("%6d %12.0f %9.1fx %9.1fx %14.4f %14.4f  %s\n", K, bytes, in_bytes / bytes, like_bytes / bytes,
                  std::sqrt(sum2 / double(std::max<size_t>(rel.size(), 1))), p99, path.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_rgl_spectral_rank: %s\n", e.what());
    return 1;
  }
  return 0;
}
