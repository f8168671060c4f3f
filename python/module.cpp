// The compiled part of the `facet` Python module (pybind11 + numpy): any material file facet
// reads (RGL .bsdf, MERL .binary, .fbrdf) as an object with batched eval / pdf / sample over
// numpy arrays, and the fit, measure and export of the command line. python/facet/__init__.py
// is the documented surface; this file checks arguments and runs facet's own code: the same
// Brdf calls as `facet eval` (so the same floats), with the GIL released and the pairs spread
// over TBB's threads, as the CLI's fits and renders are.
// Array arguments: (N, 3) directions, (N, 2) sample points, float32 or float64 (other dtypes
// and shapes raise ValueError naming the argument and the shape expected); directions must be
// of unit length within 1e-3, as `facet eval` asks, and are normalised as it normalises them.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "brdf/measured_writer.h"
#include "brdf/model_registry.h"
#include "brdf/params.h"
#include "brdf/rgl/rgl_brdf.h"
#include "brdf/rgl/spectral_pack.h"
#include "brdf/util/error.h"
#include "brdf/util/progress.h"
#include "brdf/util/quoted.h"
#include "compress/compress.h"
#include "compress/corrected_fit.h"
#include "compress/fbrdf_file.h"

namespace py = pybind11;
using namespace facet;

namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

/// `a` as a C-contiguous float array of shape (N, cols), N = `rows` unless rows < 0; the dtype
/// must be a floating type (no silent cast of integers or objects).
FloatArray rows_of(const py::array& a, const char* name, py::ssize_t cols, py::ssize_t rows = -1) {
  const std::string expected = rows < 0 ? str("(N, ", cols, ")") : str("(", rows, ", ", cols, ")");
  if (a.dtype().kind() != 'f')
    throw py::value_error(str(name, ": expected a float32 or float64 array of shape ", expected, ", got dtype ",
                              std::string(py::str(a.dtype()))));
  if (a.ndim() != 2 || a.shape(1) != cols || (rows >= 0 && a.shape(0) != rows)) {
    std::string got = "(";
    for (py::ssize_t k = 0; k < a.ndim(); ++k) got += str(k ? ", " : "", a.shape(k));
    got += a.ndim() == 1 ? ",)" : ")";
    throw py::value_error(str(name, ": expected shape ", expected, ", got ", got));
  }
  return FloatArray::ensure(a);
}

/// Unit directions from an (N, 3) array: checked (finite, |w| = 1 within 1e-3) and normalised.
std::vector<Vec3> directions(const py::array& a, const char* name, py::ssize_t rows = -1) {
  FloatArray f = rows_of(a, name, 3, rows);
  auto v = f.unchecked<2>();
  std::vector<Vec3> out(size_t(f.shape(0)));
  for (py::ssize_t i = 0; i < f.shape(0); ++i) {
    Vec3 w{v(i, 0), v(i, 1), v(i, 2)};
    const float len = length(w);
    if (!std::isfinite(len) || std::abs(len - 1.f) > 1e-3f)
      throw py::value_error(str(name, "[", i, "] = (", w.x, ", ", w.y, ", ", w.z, ") has length ", len,
                                "; directions must be unit vectors (within 1e-3)"));
    out[size_t(i)] = normalize(w);
  }
  return out;
}

/// Run body(i) for i in [0, n) over TBB's threads, with the GIL released.
template <class F>
void parallel(size_t n, const F& body) {
  py::gil_scoped_release release;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) body(i);
  });
}

/// A material file, loaded.
struct Material {
  BrdfPtr brdf;
  std::string path, format;

  std::vector<float> lambdas(const std::optional<std::vector<float>>& wavelengths) const {
    if (!wavelengths) return {};
    if (wavelengths->empty()) throw py::value_error("wavelengths: an empty list (give None for the native bands)");
    check_wavelengths(*brdf, *wavelengths, path, "wavelengths");
    return *wavelengths;
  }

  py::array_t<float> eval(const py::array& wi_a, const py::array& wo_a,
                          const std::optional<std::vector<float>>& wavelengths) const {
    const std::vector<float> lambda = lambdas(wavelengths);
    const std::vector<Vec3> wi = directions(wi_a, "wi");
    const std::vector<Vec3> wo = directions(wo_a, "wo", py::ssize_t(wi.size()));
    const size_t nb = lambda.empty() ? brdf->bands().size() : lambda.size();
    if (nb == 0) throw py::value_error(str(path, ": the material has no native bands; give wavelengths"));
    py::array_t<float> out({py::ssize_t(wi.size()), py::ssize_t(nb)});
    float* o = out.mutable_data();
    parallel(wi.size(), [&](size_t i) {
      std::span<float> row(o + i * nb, nb);
      if (lambda.empty()) brdf->eval_bands(wi[i], wo[i], row);
      else brdf->eval(wi[i], wo[i], lambda, row);
    });
    return out;
  }

  py::array_t<float> pdf(const py::array& wi_a, const py::array& wo_a) const {
    const std::vector<Vec3> wi = directions(wi_a, "wi");
    const std::vector<Vec3> wo = directions(wo_a, "wo", py::ssize_t(wi.size()));
    py::array_t<float> out(py::ssize_t(wi.size()));
    float* o = out.mutable_data();
    parallel(wi.size(), [&](size_t i) { o[i] = brdf->pdf(wi[i], wo[i]); });
    return out;
  }

  py::tuple sample(const py::array& wi_a, const py::array& u_a,
                   const std::optional<std::vector<float>>& wavelengths) const {
    std::vector<float> lambda = lambdas(wavelengths);
    const bool native = lambda.empty();
    if (native) lambda.assign(brdf->bands().begin(), brdf->bands().end());
    if (lambda.empty()) throw py::value_error(str(path, ": the material has no native bands; give wavelengths"));
    const std::vector<Vec3> wi = directions(wi_a, "wi");
    FloatArray u = rows_of(u_a, "u", 2, py::ssize_t(wi.size()));
    auto uv = u.unchecked<2>();
    for (py::ssize_t i = 0; i < u.shape(0); ++i)
      for (int k = 0; k < 2; ++k)
        if (!(uv(i, k) >= 0.f && uv(i, k) < 1.f))
          throw py::value_error(str("u[", i, "] = (", uv(i, 0), ", ", uv(i, 1), "): sample points must lie in [0, 1)^2"));
    const size_t n = wi.size(), nb = lambda.size();
    py::array_t<float> wo({py::ssize_t(n), py::ssize_t(3)}), weight({py::ssize_t(n), py::ssize_t(nb)}),
        pdf(static_cast<py::ssize_t>(n));
    float *pw = wo.mutable_data(), *pf = weight.mutable_data(), *pp = pdf.mutable_data();
    const float* pu = u.data();
    parallel(n, [&](size_t i) {
      std::span<float> f(pf + i * nb, nb);
      const Vec2 ui{pu[2 * i], pu[2 * i + 1]};
      BrdfSample s;
      if (native) {  // the native bands (RGB: the channels themselves, as eval() gives them)
        s = brdf->sample(wi[i], ui);
        if (s.pdf > 0.f) brdf->eval_bands(wi[i], s.wo, f);
      } else {
        s = brdf->sample_eval(wi[i], ui, lambda, f);
      }
      pw[3 * i] = s.wo.x, pw[3 * i + 1] = s.wo.y, pw[3 * i + 2] = s.wo.z;
      pp[i] = s.pdf;
      // The estimator's weight fr·cos θo / pdf; 0 for a failed sample (pdf 0).
      const float scale = s.pdf > 0.f ? std::abs(s.wo.z) / s.pdf : 0.f;
      for (float& v : f) v = s.pdf > 0.f ? v * scale : 0.f;
    });
    return py::make_tuple(wo, weight, pdf);
  }
};

Material load(const std::string& path, float lambda_min, float lambda_max) {
  if (!std::filesystem::exists(path)) fail(path, ": no such file");
  LoadOptions o;
  o.lambda_min = lambda_min;
  o.lambda_max = lambda_max;
  Material m;
  m.path = path;
  m.format = compress::is_fbrdf(path)                            ? "fbrdf"
             : compress::is_corrected_fit(path)                    ? "corrected_fit"
             : detect_measured_format(path) == MeasuredFormat::Merl ? "merl"
                                                                     : "rgl";
  py::gil_scoped_release release;
  m.brdf = compress::load_material_file(path, o);
  return m;
}

/// The fit of the command line (`facet fit`): its report as JSON text, the .fbrdf written when
/// `out` is given.
std::string fit(const std::string& path, const std::string& preset, const std::optional<std::string>& out,
                std::optional<double> target_error, bool progress, int threads, float lambda_min,
                float lambda_max, int validation_pairs) {
  compress::FitOptions o;
  o.preset = preset;
  o.lambda_min = lambda_min;
  o.lambda_max = lambda_max;
  o.threads = threads;
  o.progress = progress;
  o.validation_pairs = validation_pairs;
  o.input_name = path;
  o.input_file = path;
  if (out) compress::check_fit_output(*out);
  py::gil_scoped_release release;
  const bool was = progress_enabled();
  set_progress_enabled(progress);
  struct Restore {
    bool v;
    ~Restore() { set_progress_enabled(v); }
  } restore{was};
  LoadOptions lo;
  lo.lambda_min = lambda_min;
  lo.lambda_max = lambda_max;
  BrdfPtr brdf = compress::load_material_file(path, lo);
  compress::FitResult r =
      target_error ? compress::fit_to_target(*brdf, o, *target_error,
                                             [progress](const std::string& line) {
                                               if (progress) std::fprintf(stderr, "facet.fit: %s\n", line.c_str());
                                             })
                   : compress::fit_brdf(*brdf, o);
  if (out) compress::save_fit(r, *out);
  return r.report.to_json(false).dump();
}

py::dict written(const MeasuredWriteResult& r, const std::string& out) {
  py::dict d;
  d["path"] = out;
  d["format"] = r.merl ? "merl" : "rgl";
  d["layout"] = r.layout;
  d["bytes"] = r.bytes;
  d["seconds"] = r.seconds;
  return d;
}

py::dict measure(const std::string& model, const std::map<std::string, std::string>& params,
                 const std::string& preset, const std::string& out, bool rgb, bool isotropic, int reduction,
                 float merl_max_theta, bool progress) {
  const MeasuredOutput target(out);
  std::vector<std::string> kv;
  for (const auto& [k, v] : params) kv.push_back(k + "=" + v);
  MeasuredWriteOptions o;
  o.preset = preset;
  o.rgb = rgb;
  o.isotropic = isotropic;
  o.reduction = reduction;
  o.merl_max_theta = merl_max_theta;
  o.progress = progress;
  MeasuredWriteResult r;
  {
    py::gil_scoped_release release;
    r = measure_model("facet.measure", model, kv, "params", target, o);
  }
  return written(r, out);
}

py::dict export_file(const std::string& path, const std::string& out, const std::string& preset, bool progress) {
  if (!std::filesystem::exists(path)) fail(path, ": no such file");
  const MeasuredOutput target(out);
  MeasuredWriteResult r;
  {
    py::gil_scoped_release release;
    BrdfPtr m = compress::load_material_file(path);
    MeasuredWriteOptions o = export_options(*m, path, target, preset);
    o.progress = progress;
    r = write_measured(*m, target, o);
  }
  return written(r, out);
}

py::dict pack_file(const std::string& path, const std::string& out, int rank, const std::string& norm) {
  if (norm != "cie" && norm != "flat") fail("facet.pack: norm must be 'cie' or 'flat', not ", quoted(norm));
  SpectralPackOptions o;
  o.rank = rank;
  o.cie_norm = norm == "cie";
  SpectralPackStats st;
  {
    py::gil_scoped_release release;
    st = pack_rgl_file(path, out, o);
  }
  py::dict d;
  d["path"] = out;
  d["bytes"] = st.bytes;
  d["rank"] = st.rank;
  d["bands"] = st.bands;
  d["row_rel_rms"] = st.row_rel_rms;
  d["row_rel_p99"] = st.row_rel_p99;
  d["vndf_stored"] = st.vndf_stored;
  return d;
}

py::dict correct_file(const std::string& path, const std::string& fit, const std::string& out, uint32_t grid) {
  compress::CorrectionOptions o;
  o.grid = grid;
  compress::CorrectedFitStats st;
  {
    py::gil_scoped_release release;
    st = compress::write_corrected_fit(path, fit, out, o);
  }
  py::dict d;
  d["path"] = out;
  d["bytes"] = st.bytes;
  d["fit_bytes"] = st.fit_bytes;
  d["grid"] = st.grid;
  d["bands"] = st.bands;
  d["incidences"] = st.incidences;
  d["log_rms_before"] = st.log_rms_before;
  d["log_rms_after"] = st.log_rms_after;
  return d;
}

}  // namespace

PYBIND11_MODULE(_facet, m) {
  m.doc() = "facet's compiled core; use the `facet` package (python/facet/__init__.py).";
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      error(e.what());
    }
  });
  py::class_<Material>(m, "Material")
      .def_property_readonly("path", [](const Material& x) { return x.path; })
      .def_property_readonly("format", [](const Material& x) { return x.format; })
      .def_property_readonly("kind", [](const Material& x) {
        return x.brdf->band_kind() == BandKind::Rgb ? "rgb" : "spectral";
      })
      .def_property_readonly("isotropic", [](const Material& x) { return x.brdf->isotropic(); })
      .def_property_readonly("two_sided", [](const Material& x) { return x.brdf->two_sided(); })
      .def_property_readonly("memory_bytes", [](const Material& x) { return x.brdf->memory_bytes(); })
      .def_property_readonly("bands", [](const Material& x) {
        auto b = x.brdf->bands();
        return py::array_t<float>(py::ssize_t(b.size()), b.data());
      })
      .def("describe", [](const Material& x) { return compress::describe_material_file(x.path, x.brdf.get()); })
      .def("summary", [](const Material& x) { return x.brdf->describe(); })
      .def("eval", &Material::eval, py::arg("wi"), py::arg("wo"), py::arg("wavelengths") = py::none())
      .def("pdf", &Material::pdf, py::arg("wi"), py::arg("wo"))
      .def("sample", &Material::sample, py::arg("wi"), py::arg("u"), py::arg("wavelengths") = py::none());
  m.def("load", &load, py::arg("path"), py::arg("lambda_min") = 0.f, py::arg("lambda_max") = 1e30f);
  m.def("fit", &fit, py::arg("path"), py::arg("preset"), py::arg("out"), py::arg("target_error"),
        py::arg("progress"), py::arg("threads"), py::arg("lambda_min"), py::arg("lambda_max"),
        py::arg("validation_pairs"));
  m.def("measure", &measure, py::arg("model"), py::arg("params"), py::arg("preset"), py::arg("out"),
        py::arg("rgb"), py::arg("isotropic"), py::arg("reduction"), py::arg("merl_max_theta"), py::arg("progress"));
  m.def("export", &export_file, py::arg("path"), py::arg("out"), py::arg("preset"), py::arg("progress"));
  m.def("pack", &pack_file, py::arg("path"), py::arg("out"), py::arg("rank"), py::arg("norm"));
  m.def("correct", &correct_file, py::arg("path"), py::arg("fit"), py::arg("out"), py::arg("grid"));
  m.def("unpack", [](const std::string& path, const std::string& out) {
    py::gil_scoped_release release;
    return compress::unpack_to_rgl(path, out);
  }, py::arg("path"), py::arg("out"));
  m.def("preset_names", [] { return compress::preset_names(); });
  m.def("model_names", [] {
    std::vector<std::string> names;
    for (const auto& i : list_models()) names.push_back(i.name);
    return names;
  });
}
