// Writing files so that no half-written output is ever left behind: the bytes go to a
// temporary file beside the target (same folder, so the rename stays on one file system) and
// the temporary is renamed over the target only once everything was written and flushed.
// A failure, or an AtomicFile that is destroyed without commit(), removes the temporary.
#pragma once

#include <cstdio>
#include <string>

namespace facet {

class AtomicFile {
 public:
  /// Create the temporary for `path`; throws facet::Error naming path if it cannot.
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Append bytes; throws facet::Error naming the target on a short write (disk full, ...).
  void write(const void* data, size_t size);
  /// Flush, close and rename into place; throws on failure (the temporary is then removed).
  void commit();
  const std::string& temp_path() const { return temp_; }

 private:
  void abandon();
  std::string path_, temp_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

/// The whole of a file at once.
void write_file_atomic(const std::string& path, const void* data, size_t size);
inline void write_text_file_atomic(const std::string& path, const std::string& text) {
  write_file_atomic(path, text.data(), text.size());
}

/// A temporary name beside `path` that keeps its extension last ("dir/.name.tmp1234.png"), for
/// writers (like image libraries) that pick the format from the extension.
std::string temp_sibling(const std::string& path);
/// Whether a file name (no folder) is one temp_sibling makes: ".STEM.tmpPID-N.EXT", the
/// leftover of a write that was interrupted (a folder scan must not take it as an input).
bool is_temp_sibling_name(const std::string& filename);

}  // namespace facet
