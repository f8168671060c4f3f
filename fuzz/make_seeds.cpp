// Writes the binary seed corpora of fuzz/corpus/ (rgl, merl, merl_reduced, fbrdf, exr) into the folder
// given as the only argument: small valid files of each format (and a few near misses), so
// that the fuzzers start from inputs the parsers accept. Run once by hand when a format
// changes (scripts/fuzz.sh --make-seeds); the text seeds (scene, obj) are written by hand.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "brdf/rgl/rgl_tables.h"
#include "brdf/rgl/spectral_pack.h"
#include "brdf/rgl/tensor_file.h"
#include "brdf/util/error.h"
#include "compress/corrected_fit.h"
#include "compress/fbrdf_file.h"
#include "compress/presets.h"
#include "compress/spectral_basis.h"
#include "brdf/rgl_test_tables.h"
#include "fuzz/targets.h"
#include "renderer/image/image.h"
#include "renderer/image/render_files.h"

using namespace facet;
namespace fs = std::filesystem;

namespace {

std::vector<char> slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}
void spit(const std::string& p, const void* d, size_t n) {
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(static_cast<const char*>(d), std::streamsize(n));
}
// fuzz_merl and fuzz_fbrdf take a mode byte first (see their files).
void with_mode(const std::string& p, char mode, const std::vector<char>& body) {
  std::vector<char> d{mode};
  d.insert(d.end(), body.begin(), body.end());
  spit(p, d.data(), d.size());
}

compress::FactoredModel small_model(int bands) {
  compress::FactoredModel m;
  m.grid = compress::make_grid(6, 3, 5, 3, 4, true);
  m.source = "fuzz seed";
  for (int b = 0; b < bands; ++b) {
    m.wavelengths.push_back(450.f + 100.f * b);
    compress::BandTables t;
    t.rho_d = 0.1f * b;
    t.rho_s = 1.5f + b;
    for (size_t k = 0; k < m.grid.d_size(); ++k) t.D.push_back(float(1.0 / (1 + k + b)));
    for (int k = 0; k < m.grid.theta_d.n; ++k) t.F.push_back(1.f + 0.25f * k);
    for (int k = 0; k < m.grid.g.n; ++k) t.G.push_back(k + 1 == m.grid.g.n ? 0.f : 1.f - 0.2f * k);
    m.bands.push_back(t);
  }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds OUT_DIR (writes OUT_DIR/{rgl,merl,merl_reduced,fbrdf,exr}/...)\n");
    return 2;
  }
  const fs::path out = argv[1];
  for (const char* t : {"rgl", "merl", "merl_reduced", "fbrdf", "exr"}) fs::create_directories(out / t);
  try {
    // RGL: tiny spectral anisotropic and RGB isotropic tables.
    test::RandomTablesSpec spec;
    spec.ndf_w = 4, spec.ndf_h = 3, spec.vndf_w = 4, spec.vndf_h = 3, spec.n = 3, spec.n_theta = 2, spec.n_phi = 3;
    spec.wavelengths = {450.f, 550.f, 650.f};
    write_rgl_file((out / "rgl/spectral_aniso.bsdf").string(), test::random_rgl_tables(spec, 1));
    // A spectral pack of the same tables (their random vndf is stored: not the recomputed one).
    SpectralPackOptions pack;
    pack.rank = 2;
    write_spectral_pack(test::random_rgl_tables(spec, 1), (out / "rgl/spectral_pack.bsdf").string(), pack);
    // A corrected fit (compress/corrected_fit.h) of the same tables, the small model below as its
    // fit (f16, with its checksum: the corrected fit's reader checks it), a 2 x 2 correction.
    {
      const std::string file = (out / "rgl/tmp.bsdf").string(), fit = (out / "rgl/tmp.fbrdf").string();
      write_rgl_file(file, test::random_rgl_tables(spec, 1));
      compress::write_fbrdf(fit, small_model(3), compress::Precision::F16, nullptr, "");
      compress::CorrectionOptions co;
      co.grid = 2;
      compress::write_corrected_fit(file, fit, (out / "rgl/corrected_fit.bsdf").string(), co);
      fs::remove(file);
      fs::remove(fit);
    }
    spec.rgb = true;
    spec.n_phi = 1;
    write_rgl_file((out / "rgl/rgb_iso.bsdf").string(), test::random_rgl_tables(spec, 2));

    // MERL: the header alone (even mode: as is), and header + a block of doubles that the
    // target repeats to the full size (odd mode): positive, one negative (no data), one NaN.
    int32_t dims[3] = {90, 90, 180};
    std::vector<char> header(reinterpret_cast<char*>(dims), reinterpret_cast<char*>(dims) + 12);
    with_mode((out / "merl/header_only").string(), 0, header);
    for (int variant = 0; variant < 3; ++variant) {
      std::vector<double> block = {0.5, 0.25, 1.0, 2.0};
      if (variant == 1) block[1] = -1.0;
      if (variant == 2) block[2] = std::nan("");
      std::vector<char> body = header;
      body.insert(body.end(), reinterpret_cast<char*>(block.data()), reinterpret_cast<char*>(block.data() + block.size()));
      with_mode((out / ("merl/filled_" + std::to_string(variant))).string(), 1, body);
    }

    // The reduced MERL table (fuzz_merl_reduced: the file as it is): whole files of its
    // dimensions, all data, with a no-data cell, a NaN, and one cut short.
    {
      const int32_t rd[3] = {fuzz::kMerlReducedDims[0], fuzz::kMerlReducedDims[1], fuzz::kMerlReducedDims[2]};
      const size_t n = 3 * size_t(rd[0]) * size_t(rd[1]) * size_t(rd[2]);
      for (int variant = 0; variant < 4; ++variant) {
        std::vector<double> v(n);
        for (size_t i = 0; i < n; ++i) v[i] = 0.01 * double(i + 1);
        if (variant == 1) v[n / 3 + 2] = -1.0;
        if (variant == 2) v[5] = std::nan("");
        std::vector<char> f(reinterpret_cast<const char*>(rd), reinterpret_cast<const char*>(rd) + 12);
        f.insert(f.end(), reinterpret_cast<char*>(v.data()), reinterpret_cast<char*>(v.data() + n));
        if (variant == 3) f.resize(f.size() - 8);
        spit((out / ("merl_reduced/table_" + std::to_string(variant))).string(), f.data(), f.size());
      }
    }

    // .fbrdf: f32 without a basis, f16 with a rank-1 basis; as is (even) and without their
    // checksum, which the target appends (odd).
    compress::FactoredModel m = small_model(3);
    std::string p = (out / "fbrdf/tmp.fbrdf").string();
    compress::write_fbrdf(p, m, compress::Precision::F32, nullptr, "{\"preset\":\"seed\"}");
    std::vector<char> f32 = slurp(p);
    compress::DBasis basis = compress::fit_d_basis(m.bands, 1, 1e-3, true);
    compress::write_fbrdf(p, m, compress::Precision::F16, &basis, "");
    std::vector<char> f16 = slurp(p);
    fs::remove(p);
    with_mode((out / "fbrdf/f32").string(), 0, f32);
    with_mode((out / "fbrdf/f32_nochecksum").string(), 1, std::vector<char>(f32.begin(), f32.end() - 8));
    with_mode((out / "fbrdf/f16_basis_nochecksum").string(), 1, std::vector<char>(f16.begin(), f16.end() - 8));
    // Version 4 with two lobes, F of (θd, φd) and a D basis per lobe, without its checksum.
    compress::FactoredModel two = small_model(3);
    two.grid.f_phi.n = two.grid.phi_d.n;
    for (auto& t : two.bands) t.F.assign(two.grid.f_size(), 0.5f);
    two.extra_lobes.push_back(two.bands);
    for (auto& t : two.extra_lobes[0]) t.rho_d = 0.f;
    std::vector<compress::LobeBases> bases(2);
    for (int k = 0; k < 2; ++k) bases[size_t(k)].d = compress::fit_d_basis(two.bands, 1, 1e-3, true);
    compress::write_fbrdf(p, two, compress::Precision::F16, bases, "{}");
    std::vector<char> lobes = slurp(p);
    fs::remove(p);
    with_mode((out / "fbrdf/v4_lobes_nochecksum").string(), 1, std::vector<char>(lobes.begin(), lobes.end() - 8));
    // Version 5: the same two lobes with a narrowing table (narrowing.h), without its checksum.
    for (int j = 0; j < two.grid.theta_d.n; ++j) two.grid.narrowing.push_back(1.f - 0.8f * float(j) / float(two.grid.theta_d.n));
    compress::write_fbrdf(p, two, compress::Precision::F16, bases, "{}");
    std::vector<char> narrow = slurp(p);
    fs::remove(p);
    with_mode((out / "fbrdf/v5_narrowing_nochecksum").string(), 1, std::vector<char>(narrow.begin(), narrow.end() - 8));
    // Version 8: the same with a diffuse shape, F and Q held by bases (f16 coefficients).
    for (size_t b = 0; b < two.bands.size(); ++b)
      for (int i = 0; i < two.grid.g.n; ++i) two.bands[b].Q.push_back(1.f - 0.1f * float(b + 1) * float(i) / float(two.grid.g.n));
    for (int k = 0; k < 2; ++k) {
      std::vector<std::vector<float>> fs;
      for (const auto& t : k == 0 ? two.bands : two.extra_lobes[0]) fs.push_back(t.F);
      bases[size_t(k)].f = compress::fit_table_basis(fs, 1, 1e-3, true, false, true);
    }
    std::vector<std::vector<float>> qs;
    for (const auto& t : two.bands) qs.push_back(t.Q);
    bases[0].q = compress::fit_table_basis(qs, 2, 1e-3, true, false, true);
    compress::write_fbrdf(p, two, compress::Precision::F16, bases, "{}");
    std::vector<char> v8 = slurp(p);
    fs::remove(p);
    with_mode((out / "fbrdf/v8_bases_nochecksum").string(), 1, std::vector<char>(v8.begin(), v8.end() - 8));

    // EXR: a render (mean + variance layers and the facet:* keys), RGB, RGBA, 1 and 2 channels.
    render::Image mean(3, 2, 3), var(3, 2, 3);
    for (size_t i = 0; i < mean.pixels.size(); ++i) mean.pixels[i] = 0.1f * float(i), var.pixels[i] = 0.01f;
    render::ImageMetadata meta = {{"facet:spp", "4"},          {"facet:first_sample", "0"},
                                  {"facet:sample_ranges", "0-4"}, {"facet:scene", "/s.json"},
                                  {"facet:scene_hash", "00"},   {"facet:seed", "1"},
                                  {"facet:nan_samples", "0"},   {"facet:lambda_range_nm", "360-830"},
                                  {"facet:materials", "m=x"},   {"facet:exposure", "0"}};
    render::write_exr_layers((out / "exr/render.exr").string(), {{"", &mean}, {"variance", &var}}, meta);
    render::write_exr((out / "exr/rgb_half.exr").string(), mean, {}, true);
    render::Image rgba(2, 2, 4);
    for (size_t i = 0; i < rgba.pixels.size(); ++i) rgba.pixels[i] = 0.5f;
    render::write_exr((out / "exr/rgba.exr").string(), rgba);
  } catch (const Error& e) {
    std::fprintf(stderr, "fuzz_make_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
