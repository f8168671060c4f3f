// Rewrite a tensor file (brdf/rgl/tensor_file.h) with fields edited: what the malformed-file
// tests of the spectral pack and the corrected fit start from.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "brdf/rgl/tensor_file.h"

namespace facet::test {

/// Rewrite a tensor file with one field changed by `edit` (its dtype, shape and raw bytes).
using FieldEdit = std::function<void(std::string& name, Dtype& dtype, std::vector<uint64_t>& shape,
                                     std::vector<std::byte>& data)>;
inline void rewrite(const std::string& in, const std::string& out, const FieldEdit& edit) {
  std::vector<std::string> names;
  std::vector<Dtype> types;
  std::vector<std::vector<uint64_t>> shapes;
  std::vector<std::vector<std::byte>> blobs;
  {
    TensorFile f(in);
    for (const TensorField& field : f.fields()) {
      auto b = f.bytes(field);
      names.push_back(field.name);
      types.push_back(field.dtype);
      shapes.push_back(field.shape);
      blobs.emplace_back(b.begin(), b.end());
    }
  }
  for (size_t i = 0; i < names.size(); ++i) edit(names[i], types[i], shapes[i], blobs[i]);
  std::vector<TensorWriteField> fields;
  for (size_t i = 0; i < names.size(); ++i)
    if (!names[i].empty()) fields.push_back({names[i], types[i], shapes[i], blobs[i].data()});
  write_tensor_file(out, fields);
}

}  // namespace facet::test
