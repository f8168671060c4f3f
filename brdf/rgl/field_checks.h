// Field-by-field checks of a tensor file's contents, shared by the readers of RGL .bsdf files
// (rgl_tables.cpp) and of facet's spectral packs (spectral_pack.cpp): every error names the
// file, the field and what was expected.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "brdf/rgl/rgl_tables.h"
#include "brdf/rgl/tensor_file.h"

namespace facet::rgl_fields {

/// The field of that name with that dtype and number of dimensions (layout: for the message).
const TensorField& expect(const TensorFile& file, const std::string& name, Dtype dtype, size_t ndim,
                          const char* layout);
/// Dimension `dim` of f is `value` (what: for the message).
void expect_dim(const TensorFile& file, const TensorField& f, size_t dim, uint64_t value, const char* what);
/// A 2-D table of at least 2 × 2 (and at most 2³⁰ a side) nodes.
void expect_table_dims(const std::string& where, const char* name, uint64_t h, uint64_t w);
/// n zeroed floats; large buffers are marked for transparent huge pages.
std::vector<float> big_vector(size_t n);
/// The whole field as floats (any numeric dtype; f16 decoded).
std::vector<float> read_all(const TensorFile& file, const TensorField& f);
/// Finite values, optionally non-negative; the error names the first offending element.
void check_values(const std::string& where, const char* name, const std::vector<float>& v, bool non_negative);
/// A grid: non-empty, finite, in [lo, hi], strictly increasing.
void check_grid(const std::string& where, const char* name, const std::vector<float>& v, float lo, float hi,
                const char* unit);

/// The fields RGL files and spectral packs share: description, incidence grid, ndf, σ and the
/// jacobian flag, checked for dtype and shape.
struct SharedFields {
  const TensorField *description, *theta_i, *phi_i, *ndf, *sigma, *jacobian;
};
SharedFields expect_shared_fields(const TensorFile& file);
/// Copy them into t (description, θi, φi, ndf and σ with their sizes, the jacobian flag).
void read_shared_fields(const TensorFile& file, const SharedFields& f, RglTables& t);

}  // namespace facet::rgl_fields
