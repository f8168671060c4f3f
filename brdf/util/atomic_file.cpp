// Atomic file writes (see atomic_file.h).
#include "brdf/util/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "brdf/util/error.h"

namespace facet {

std::string temp_sibling(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  std::filesystem::path p(path);
  std::string name = "." + p.stem().string() + ".tmp" + std::to_string(::getpid()) + "-" +
                     std::to_string(counter++) + p.extension().string();
  return (p.parent_path() / name).string();
}

bool is_temp_sibling_name(const std::string& n) {
  if (n.size() < 2 || n[0] != '.') return false;
  // ".STEM.tmp" then digits, '-', digits, then the extension (if any) up to the end.
  for (size_t at = n.find(".tmp", 1); at != std::string::npos; at = n.find(".tmp", at + 1)) {
    size_t q = at + 4, d = q;
    while (q < n.size() && std::isdigit(static_cast<unsigned char>(n[q]))) ++q;
    if (q == d || q >= n.size() || n[q] != '-') continue;
    d = ++q;
    while (q < n.size() && std::isdigit(static_cast<unsigned char>(n[q]))) ++q;
    if (q == d) continue;
    if (q == n.size() || (n[q] == '.' && n.find('.', q + 1) == std::string::npos)) return at > 1;
  }
  return false;
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), temp_(temp_sibling(path_)) {
  file_ = std::fopen(temp_.c_str(), "wb");
  if (!file_) fail(path_, ": cannot create '", temp_, "' (", std::strerror(errno), ")");
}

AtomicFile::~AtomicFile() {
  if (!committed_) abandon();
}

void AtomicFile::abandon() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  std::remove(temp_.c_str());
}

void AtomicFile::write(const void* data, size_t size) {
  if (!file_) fail(path_, ": write after commit");
  if (size && std::fwrite(data, 1, size, file_) != size) {
    int e = errno;
    abandon();
    fail(path_, ": write failed (", std::strerror(e), ")");
  }
}

void AtomicFile::commit() {
  if (!file_) fail(path_, ": commit twice");
  bool ok = std::fflush(file_) == 0;
  int e = errno;
  ok = (std::fclose(file_) == 0) && ok;
  file_ = nullptr;
  if (!ok) {
    std::remove(temp_.c_str());
    fail(path_, ": write failed (", std::strerror(e), ")");
  }
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    e = errno;
    std::remove(temp_.c_str());
    fail(path_, ": cannot move the written file into place (", std::strerror(e), ")");
  }
  committed_ = true;
}

void write_file_atomic(const std::string& path, const void* data, size_t size) {
  AtomicFile f(path);
  f.write(data, size);
  f.commit();
}

}  // namespace facet
