// Outputs of one command, written so that a failure leaves every existing file as it was:
// every output path is checked before any work (not a folder, its folder there or creatable
// and writable, not one of the command's inputs, not named twice), each file is written to a
// temporary beside it, and only when all of them were written are they renamed into place.
// An OutputFiles destroyed before commit() removes its temporaries.
//
// Outputs that must change together (a render's EXR and PNG, two loose files in a folder the
// user chose, where a staged folder cannot take their place) are committed with a journal:
// POSIX renames one file at a time, so no ordering of two renames leaves a reader the old
// pair or the new one at every instant. Instead, once both temporaries are written, a small
// journal (".STEM.pair-journal" beside them: the writer's PID and each temporary with its
// target) is written atomically — that rename is the commit point — then the temporaries
// are renamed into place and the journal removed. A process killed before the journal
// leaves the old pair (and temporaries that the next write removes); killed after it, the
// journal names the new pair, and finish_journal(), which the next writer and every reader of
// the pair call first, completes the renames. So what a reader through facet sees is always
// one whole pair, the previous or the new.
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

/// Complete the write that `journal` records, if it is there and its writer is gone: rename
/// each temporary that is still there onto its target, then remove the journal. Returns
/// whether it completed one. A journal of a running writer is left alone (returns false);
/// one that is not a journal, or names a path outside its folder, throws facet::Error naming
/// it; renames that fail (a read-only folder) throw too.
bool finish_journal(const std::string& journal);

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
  /// commit() through `journal` (see the top of this file): every output must lie in the
  /// journal's folder. A journal left there by a writer that is gone is completed first; one
  /// of a writer still running is refused (two writes of one pair at once).
  void commit_journaled(const std::string& journal);

 private:
  struct Entry {
    std::string path, what, temp;
  };
  std::vector<Entry> inputs_, outputs_;
  bool committed_ = false;
};

}  // namespace facet::render
