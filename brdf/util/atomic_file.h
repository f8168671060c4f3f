// Writing files so that no half-written output is ever left behind: the bytes go to a
// temporary file beside the target (same folder, so the rename stays on one file system) and
// the temporary is renamed over the target only once everything was written and flushed.
// A failure, or an AtomicFile that is destroyed without commit(), removes the temporary.
// A set of several outputs is written all or nothing the same way, a folder at a time
// (StagedFolder: `facet run`, `facet batch summary`, `facet batch merge`).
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

/// A folder of outputs written all or nothing: into a staging folder beside it (temp_sibling's
/// ".NAME.tmpPID-N"), which then takes the output folder's place in one rename (renameat2
/// RENAME_EXCHANGE; where the file system lacks it, two renames), so that a run killed at any
/// point leaves the previous complete set of outputs or the new one. The stages that killed
/// runs left beside the folder (their process gone) are removed when a new one is made.
/// Destroyed without commit(): the stage is removed and the folder left as it was.
class StagedFolder {
 public:
  /// What the output folder holds that the run did not write (the fit cache, a user's own
  /// files): carried over into the new folder (`facet run`), or dropped with the old set (a
  /// folder that is wholly the run's, as a batch plan's summary/).
  enum class Others { Keep, Drop };
  /// `label` names the folder in errors (the option or plan that gives it).
  StagedFolder(const std::string& final_dir, Others others, const std::string& label);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;
  /// Where the outputs are written.
  const std::string& path() const { return stage_; }
  /// Put the staged outputs in the output folder's place, at once; throws naming the folder.
  void commit();

  /// The folder as an absolute path without a trailing '/' (so that its sibling is beside it).
  static std::string folder_path(const std::string& dir);

 private:
  std::string final_, stage_, label_;
  Others others_;
};

/// Remove the staging folders beside `final_dir` (StagedFolder's, the temp siblings of its
/// name) whose process, the PID in their name, is no longer running on this machine (gone, or
/// a zombie): the leftovers of runs killed before their commit. Returns how many were removed.
/// (A stage made on another machine of a shared file system, by a run still going there, is
/// taken for stale when no process of its PID runs here.)
size_t remove_stale_stages(const std::string& final_dir);

/// Remove the temporary files temp_sibling made for `path` (".STEM.tmpPID-N.EXT" beside it)
/// whose process is no longer running here: what writes killed before their rename left.
/// Returns how many were removed.
size_t remove_stale_temp_files(const std::string& path);

/// Whether process `pid` runs on this machine: it exists (or is another user's) and is not a
/// zombie.
bool process_running(long pid);

}  // namespace facet
