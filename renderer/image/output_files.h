// Outputs of one command, written so that a failure leaves every existing file as it was:
// every output path is checked before any work (not a folder, its folder there or creatable
// and writable, not one of the command's inputs, not named twice), each file is written to a
// temporary beside it, and only when all of them were written are they renamed into place.
// An OutputFiles destroyed before commit() removes its temporaries.
#pragma once

#include <string>
#include <vector>

namespace facet::render {

/// Throws facet::Error naming `what` (e.g. "-o", "--json") and the path if `path` cannot be an
/// output: it is a folder or not a regular file, or its folder is missing (unless
/// `create_folders`: then the nearest existing ancestor must be a writable folder) or not
/// writable (a temporary file is created there and removed to find out: this is what tells a
/// read-only or pseudo file system such as /proc).
void check_output_path(const std::string& path, const std::string& what, bool create_folders = false);

/// True if a and b name the same file (the same inode when both exist, else the same
/// absolute, normalised path).
bool same_file(const std::string& a, const std::string& b);

class OutputFiles {
 public:
  OutputFiles() = default;
  ~OutputFiles();
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;

  /// Inputs that no output may overwrite; `what` names them in messages.
  void add_input(const std::string& path, const std::string& what);
  /// Check an output (check_output_path, not an input, not already added) and return the
  /// temporary to write it to (same folder, same extension, so writers that pick the format by
  /// extension still do). Folders are created here when `create_folders`.
  std::string add(const std::string& path, const std::string& what, bool create_folders = false);
  /// Rename every temporary into place (each target is checked again first).
  void commit();

 private:
  struct Entry {
    std::string path, what, temp;
  };
  std::vector<Entry> inputs_, outputs_;
  bool committed_ = false;
};

}  // namespace facet::render
