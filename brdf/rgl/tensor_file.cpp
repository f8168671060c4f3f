// Tensor file container (Dupuy & Jakob 2018 / Mitsuba TensorFile): memory-mapped reading with
// every header field checked against the file size first, and atomic writing. See tensor_file.h.
#include "brdf/rgl/tensor_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <set>

#include "brdf/util/atomic_file.h"
#include "brdf/util/error.h"
#include "brdf/util/quoted.h"

namespace facet {

namespace {

constexpr char kMagic[12] = {'t', 'e', 'n', 's', 'o', 'r', '_', 'f', 'i', 'l', 'e', '\0'};
constexpr uint64_t kPreambleBytes = 12 + 2 + 4;          // magic, version, field count
constexpr uint64_t kMinFieldHeaderBytes = 2 + 2 + 1 + 8;  // name length, ndim, dtype, offset

uint64_t align8(uint64_t v) { return (v + 7) & ~uint64_t(7); }

template <typename T>
T read_le(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof v);  // the format is little-endian, like every host facet targets
  return v;
}

template <typename Src, typename T>
void convert(const std::byte* src, uint64_t n, T* out) {
  if (n == 0) return;  // an empty field: out may be null (memcpy's pointers must not be)
  if constexpr (std::is_same_v<Src, T>) {
    std::memcpy(out, src, n * sizeof(T));
  } else {
    for (uint64_t i = 0; i < n; ++i) out[i] = static_cast<T>(read_le<Src>(src + i * sizeof(Src)));
  }
}

/// A field read from a file, for a message: its name escaped and cut (a corrupt name is
/// bytes a terminal cannot show) and where the name lies.
std::string field_label(const std::string& name, uint64_t name_offset) {
  return str("field ", quoted(name), " (name at byte ", name_offset, ")");
}
std::string field_label(const TensorField& f) { return field_label(f.name, f.name_offset); }

}  // namespace

size_t dtype_size(Dtype t) {
  switch (t) {
    case Dtype::U8: case Dtype::I8: return 1;
    case Dtype::U16: case Dtype::I16: case Dtype::F16: return 2;
    case Dtype::U32: case Dtype::I32: case Dtype::F32: return 4;
    case Dtype::U64: case Dtype::I64: case Dtype::F64: return 8;
  }
  return 0;
}

std::string dtype_name(Dtype t) {
  switch (t) {
    case Dtype::U8: return "u8";
    case Dtype::I8: return "i8";
    case Dtype::U16: return "u16";
    case Dtype::I16: return "i16";
    case Dtype::U32: return "u32";
    case Dtype::I32: return "i32";
    case Dtype::U64: return "u64";
    case Dtype::I64: return "i64";
    case Dtype::F16: return "f16";
    case Dtype::F32: return "f32";
    case Dtype::F64: return "f64";
  }
  return str("invalid(", int(t), ")");
}

uint64_t TensorField::count() const {
  uint64_t n = 1;
  for (uint64_t s : shape) n *= s;  // cannot overflow: checked when the file was parsed
  return n;
}

std::string TensorField::shape_string() const {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

TensorFile::TensorFile(const std::string& path) : path_(path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(path, ": cannot open (", std::strerror(errno), ")");
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    fail(path, ": not a regular file");
  }
  size_ = static_cast<uint64_t>(st.st_size);
  if (size_ < kPreambleBytes) {
    ::close(fd);
    fail(path, ": truncated tensor file: ", size_, " bytes, but the magic, version and field "
               "count alone take ", kPreambleBytes);
  }
  // MAP_POPULATE: fault the whole file in at once (far cheaper than page by page on copy).
  void* m = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
  int map_errno = errno;
  ::close(fd);
  if (m == MAP_FAILED) fail(path, ": cannot map the file (", std::strerror(map_errno), ")");
  ::madvise(m, size_, MADV_WILLNEED);
  map_ = m;
  data_ = static_cast<const std::byte*>(m);

  try {
    if (std::memcmp(data_, kMagic, 12) != 0)
      fail(path, ": not a tensor file (the first 12 bytes are not \"tensor_file\\0\")");
    unsigned major = unsigned(data_[12]), minor = unsigned(data_[13]);
    if (major != 1 || minor != 0)
      fail(path, ": unsupported tensor file version ", major, ".", minor, " (expected 1.0)");
    uint32_t n_fields = read_le<uint32_t>(data_ + 14);
    if (n_fields > (size_ - kPreambleBytes) / kMinFieldHeaderBytes)
      fail(path, ": field count ", n_fields, " is impossible: ", size_, " bytes hold at most ",
           (size_ - kPreambleBytes) / kMinFieldHeaderBytes, " field headers");

    uint64_t pos = kPreambleBytes;
    auto need = [&](uint64_t n, size_t index, const TensorField* f, const char* what) {
      if (n > size_ - pos)
        fail(path, ": truncated in the header of field #", index,
             f ? " " + quoted(f->name) + " (name at byte " + std::to_string(f->name_offset) + ")" : std::string(),
             ": its ", what, " needs ", n, " bytes at offset ", pos, ", the file has ", size_);
    };
    std::set<std::string> names;
    fields_.reserve(n_fields);
    for (uint32_t i = 0; i < n_fields; ++i) {
      TensorField f;
      need(2, i, nullptr, "name length");
      uint16_t name_len = read_le<uint16_t>(data_ + pos);
      pos += 2;
      need(name_len, i, nullptr, "name");
      f.name.assign(reinterpret_cast<const char*>(data_ + pos), name_len);
      f.name_offset = pos;
      pos += name_len;
      need(2, i, &f, "ndim");
      uint16_t ndim = read_le<uint16_t>(data_ + pos);
      pos += 2;
      need(1, i, &f, "dtype");
      uint8_t code = uint8_t(data_[pos]);
      pos += 1;
      f.dtype = Dtype(code);
      if (dtype_size(f.dtype) == 0)
        fail(path, ": ", field_label(f), ": unknown dtype code ", int(code), " (expected 1..11)");
      need(8, i, &f, "data offset");
      f.offset = read_le<uint64_t>(data_ + pos);
      pos += 8;
      need(uint64_t(ndim) * 8, i, &f, "shape");
      f.shape.resize(ndim);
      uint64_t bytes = dtype_size(f.dtype);
      for (uint16_t d = 0; d < ndim; ++d) {
        f.shape[d] = read_le<uint64_t>(data_ + pos + 8 * d);
        if (f.shape[d] != 0 && bytes > size_ / f.shape[d])
          fail(path, ": ", field_label(f), ": shape ", f.shape_string(), " of ",
               dtype_name(f.dtype), " is larger than the whole file (", size_, " bytes)");
        bytes *= f.shape[d];
      }
      pos += uint64_t(ndim) * 8;
      f.bytes = bytes;
      if (!names.insert(f.name).second) fail(path, ": ", field_label(f), " appears twice");
      fields_.push_back(std::move(f));
    }
    header_end_ = pos;
    for (const auto& f : fields_) {
      if (f.offset > size_ || f.bytes > size_ - f.offset)
        fail(path, ": ", field_label(f), " (", dtype_name(f.dtype), " ", f.shape_string(), ", ",
             f.bytes, " bytes at offset ", f.offset, ") runs past the end of the file (", size_,
             " bytes)");
      if (f.bytes > 0 && f.offset < header_end_)
        fail(path, ": ", field_label(f), ": data offset ", f.offset,
             " points into the header (which ends at ", header_end_, ")");
    }
  } catch (...) {
    ::munmap(map_, size_);
    map_ = nullptr;
    throw;
  }
}

TensorFile::~TensorFile() {
  if (map_) ::munmap(map_, size_);
}

const TensorField* TensorFile::find(const std::string& name) const {
  for (const auto& f : fields_)
    if (f.name == name) return &f;
  return nullptr;
}

const TensorField& TensorFile::field(const std::string& name) const {
  const TensorField* f = find(name);
  if (!f) fail(path_, ": missing field '", name, "'");
  return *f;
}

std::span<const std::byte> TensorFile::bytes(const TensorField& f) const {
  return {data_ + f.offset, static_cast<size_t>(f.bytes)};
}

template <typename T>
void TensorFile::copy_to(const TensorField& f, uint64_t first, uint64_t n, T* out) const {
  uint64_t count = f.count();
  if (first > count || n > count - first)
    fail(path_, ": ", field_label(f), ": elements [", first, ", ", first + n,
         ") are outside its ", count, " elements");
  const std::byte* src = data_ + f.offset + first * dtype_size(f.dtype);
  switch (f.dtype) {
    case Dtype::U8: convert<uint8_t>(src, n, out); break;
    case Dtype::I8: convert<int8_t>(src, n, out); break;
    case Dtype::U16: convert<uint16_t>(src, n, out); break;
    case Dtype::I16: convert<int16_t>(src, n, out); break;
    case Dtype::U32: convert<uint32_t>(src, n, out); break;
    case Dtype::I32: convert<int32_t>(src, n, out); break;
    case Dtype::U64: convert<uint64_t>(src, n, out); break;
    case Dtype::I64: convert<int64_t>(src, n, out); break;
    case Dtype::F32: convert<float>(src, n, out); break;
    case Dtype::F64: convert<double>(src, n, out); break;
    case Dtype::F16:
      for (uint64_t i = 0; i < n; ++i)
        out[i] = static_cast<T>(half_to_float(read_le<uint16_t>(src + 2 * i)));
      break;
  }
}

template void TensorFile::copy_to(const TensorField&, uint64_t, uint64_t, uint8_t*) const;
template void TensorFile::copy_to(const TensorField&, uint64_t, uint64_t, int8_t*) const;
template void TensorFile::copy_to(const TensorField&, uint64_t, uint64_t, uint16_t*) const;
template void TensorFile::copy_to(const TensorField&, uint64_t, uint64_t, int16_t*) const;
template void TensorFile::copy_to(const TensorField&, uint64_t, uint64_t, uint32_t*) const;
template void TensorFile::copy_to(const TensorField&, uint64_t, uint64_t, int32_t*) const;
template void TensorFile::copy_to(const TensorField&, uint64_t, uint64_t, uint64_t*) const;
template void TensorFile::copy_to(const TensorField&, uint64_t, uint64_t, int64_t*) const;
template void TensorFile::copy_to(const TensorField&, uint64_t, uint64_t, float*) const;
template void TensorFile::copy_to(const TensorField&, uint64_t, uint64_t, double*) const;

void write_tensor_file(const std::string& path, const std::vector<TensorWriteField>& fields) {
  // Header first: its size fixes where the (8-byte aligned) data blocks start.
  std::vector<std::byte> header;
  auto put = [&](const void* p, size_t n) {
    const std::byte* b = static_cast<const std::byte*>(p);
    header.insert(header.end(), b, b + n);
  };
  put(kMagic, 12);
  const uint8_t version[2] = {1, 0};
  put(version, 2);
  uint32_t n_fields = static_cast<uint32_t>(fields.size());
  put(&n_fields, 4);
  std::vector<uint64_t> bytes(fields.size());
  std::vector<size_t> offset_slot(fields.size());
  std::set<std::string> names;
  for (size_t i = 0; i < fields.size(); ++i) {
    const auto& f = fields[i];
    if (f.name.size() > 0xffff || f.shape.size() > 0xffff)
      fail(path, ": field '", f.name, "': name or rank too long for the format");
    if (dtype_size(f.dtype) == 0) fail(path, ": field '", f.name, "': invalid dtype");
    if (!names.insert(f.name).second) fail(path, ": field '", f.name, "' given twice");
    bytes[i] = dtype_size(f.dtype);
    for (uint64_t s : f.shape) {
      if (s != 0 && bytes[i] > std::numeric_limits<uint64_t>::max() / s)
        fail(path, ": field '", f.name, "': size overflows");
      bytes[i] *= s;
    }
    if (bytes[i] > 0 && !f.data) fail(path, ": field '", f.name, "' has no data");
    uint16_t name_len = static_cast<uint16_t>(f.name.size()), ndim = uint16_t(f.shape.size());
    put(&name_len, 2);
    put(f.name.data(), f.name.size());
    put(&ndim, 2);
    uint8_t code = static_cast<uint8_t>(f.dtype);
    put(&code, 1);
    offset_slot[i] = header.size();
    uint64_t zero = 0;
    put(&zero, 8);
    for (uint64_t s : f.shape) put(&s, 8);
  }
  uint64_t pos = header.size();
  std::vector<uint64_t> offsets(fields.size());
  for (size_t i = 0; i < fields.size(); ++i) {
    pos = align8(pos);
    offsets[i] = pos;
    std::memcpy(header.data() + offset_slot[i], &offsets[i], 8);
    pos += bytes[i];
  }

  AtomicFile out(path);
  out.write(header.data(), header.size());
  uint64_t written = header.size();
  static const char zeros[8] = {};
  for (size_t i = 0; i < fields.size(); ++i) {
    out.write(zeros, offsets[i] - written);
    written = offsets[i];
    if (bytes[i] > 0) out.write(fields[i].data, bytes[i]);
    written += bytes[i];
  }
  out.commit();
}

float half_to_float(uint16_t h) {
  uint32_t sign = uint32_t(h & 0x8000) << 16, exp = (h >> 10) & 0x1f, mant = h & 0x3ff, bits;
  if (exp == 0x1f) {
    bits = sign | 0x7f800000u | (mant << 13);  // Inf / NaN
  } else if (exp != 0) {
    bits = sign | ((exp + 112) << 23) | (mant << 13);
  } else if (mant == 0) {
    bits = sign;
  } else {  // subnormal: normalise
    int e = -1;
    do {
      ++e;
      mant <<= 1;
    } while (!(mant & 0x400));
    bits = sign | uint32_t(112 - e) << 23 | ((mant & 0x3ff) << 13);
  }
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

uint16_t float_to_half(float f) {
  uint32_t x;
  std::memcpy(&x, &f, 4);
  uint16_t sign = uint16_t((x >> 16) & 0x8000);
  uint32_t exp = (x >> 23) & 0xff, mant = x & 0x7fffff;
  if (exp == 0xff) return sign | 0x7c00 | (mant ? 0x200 : 0);  // Inf / NaN
  int e = int(exp) - 127 + 15;
  if (e >= 0x1f) return sign | 0x7c00;  // overflow → Inf
  if (e <= 0) {                           // subnormal or zero, round to nearest even
    if (e < -10) return sign;
    mant |= 0x800000;
    int shift = 14 - e;
    uint32_t half = mant >> shift, rem = mant & ((1u << shift) - 1), mid = 1u << (shift - 1);
    if (rem > mid || (rem == mid && (half & 1))) ++half;
    return sign | uint16_t(half);
  }
  uint32_t half = (uint32_t(e) << 10) | (mant >> 13), rem = mant & 0x1fff;
  if (rem > 0x1000 || (rem == 0x1000 && (half & 1))) ++half;  // may carry into the exponent
  return sign | uint16_t(half);
}

}  // namespace facet
