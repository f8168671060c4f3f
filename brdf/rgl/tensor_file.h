// The "tensor file" container of Dupuy & Jakob 2018's RGL measured BSDFs (.bsdf), also used by
// Mitsuba: a 12-byte magic "tensor_file\0", version 1.0, a field count, one header entry per
// field (name, ndim, dtype, absolute data offset, shape) and the row-major data blocks, each
// padded to 8 bytes by the writer (REFERENCES.md §1). All little-endian.
//
// Reading maps the file once (mmap) and checks every header entry — name length, ndim, dtype,
// shape, offset, byte size — against the file size before anything is allocated for it, so a
// truncated or hostile file gives a facet::Error naming the file and the field, never a crash
// or a huge allocation. Writing goes to a temporary file that is renamed into place.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace facet {

/// Element types, numbered as in the file format (Mitsuba's Struct::Type).
enum class Dtype : uint8_t {
  U8 = 1, I8 = 2, U16 = 3, I16 = 4, U32 = 5, I32 = 6, U64 = 7, I64 = 8,
  F16 = 9, F32 = 10, F64 = 11,
};
/// Bytes per element; 0 for a value that is not a valid dtype.
size_t dtype_size(Dtype t);
/// "u8", "f32", ... ("invalid(N)" for an unknown code).
std::string dtype_name(Dtype t);

struct TensorField {
  std::string name;
  Dtype dtype = Dtype::U8;
  std::vector<uint64_t> shape;
  uint64_t offset = 0;  ///< absolute position of the data in the file
  uint64_t bytes = 0;   ///< dtype_size · Π shape (checked against the file size)
  uint64_t name_offset = 0;  ///< where the field's name lies in the file (read files; for messages)
  uint64_t count() const;
  std::string shape_string() const;  ///< "[16, 8, 195, 32, 32]"
};

/// A read-only view of a tensor file, memory-mapped. Field data stay in the mapping; callers
/// copy out what they keep (so what is held in memory afterwards is only what they asked for).
class TensorFile {
 public:
  /// Map and parse the file; throws facet::Error naming the file and what is wrong.
  explicit TensorFile(const std::string& path);
  ~TensorFile();
  TensorFile(const TensorFile&) = delete;
  TensorFile& operator=(const TensorFile&) = delete;

  const std::string& path() const { return path_; }
  uint64_t file_size() const { return size_; }
  /// Offset of the first byte after the header (where data may begin).
  uint64_t header_end() const { return header_end_; }
  const std::vector<TensorField>& fields() const { return fields_; }
  /// The field of that name, or nullptr.
  const TensorField* find(const std::string& name) const;
  /// The field of that name; throws "<file>: missing field 'name'" if absent.
  const TensorField& field(const std::string& name) const;
  /// The raw bytes of a field (inside the mapping; not necessarily aligned).
  std::span<const std::byte> bytes(const TensorField& f) const;

  /// Copy elements [first, first + n) of a field, converted from its dtype to T (any numeric
  /// dtype; f16 is decoded). Throws if the range is outside the field.
  template <typename T>
  void copy_to(const TensorField& f, uint64_t first, uint64_t n, T* out) const;

 private:
  std::string path_;
  uint64_t size_ = 0, header_end_ = 0;
  const std::byte* data_ = nullptr;
  void* map_ = nullptr;
  std::vector<TensorField> fields_;
};

/// One field to write: the data are dtype_size(dtype) · Π shape bytes, row-major.
struct TensorWriteField {
  std::string name;
  Dtype dtype = Dtype::F32;
  std::vector<uint64_t> shape;
  const void* data = nullptr;
};

/// Write a tensor file (data blocks 8-byte aligned) to path via a temporary file in the same
/// directory and a rename, so a failure never leaves a half-written file at path.
void write_tensor_file(const std::string& path, const std::vector<TensorWriteField>& fields);

/// IEEE half ↔ float conversions (used for f16 fields).
float half_to_float(uint16_t h);
uint16_t float_to_half(float f);

}  // namespace facet
