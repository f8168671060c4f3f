// Checked, all-or-nothing outputs (see output_files.h).
#include "renderer/image/output_files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "brdf/util/atomic_file.h"
#include "brdf/util/error.h"

namespace facet::render {

namespace fs = std::filesystem;

namespace {

// Create and remove a file in `dir`; the error text if that fails.
std::string probe_writable(const fs::path& dir) {
  std::string probe = temp_sibling((dir / "facet-probe").string());
  int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) return std::strerror(errno);
  ::close(fd);
  ::unlink(probe.c_str());
  return "";
}

}  // namespace

void check_output_path(const std::string& path, const std::string& what, bool create_folders) {
  if (path.empty()) fail(what, ": empty output path");
  std::error_code ec;
  fs::file_status st = fs::status(path, ec);
  if (fs::is_directory(st)) fail(what, ": ", path, " is a folder; expected a file name");
  if (fs::exists(st) && !fs::is_regular_file(st)) fail(what, ": ", path, " exists and is not a regular file");
  fs::path dir = fs::absolute(path, ec).parent_path();
  fs::path existing = dir;
  while (!existing.empty() && !fs::exists(existing, ec)) {
    if (!create_folders) fail(what, ": ", path, ": the folder ", dir.string(), " does not exist");
    existing = existing.parent_path();
  }
  if (!fs::is_directory(existing, ec)) fail(what, ": ", path, ": ", existing.string(), " is not a folder");
  std::string err = probe_writable(existing);
  if (!err.empty()) fail(what, ": ", path, ": cannot write in ", existing.string(), " (", err, ")");
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  return fs::absolute(a, ec).lexically_normal() == fs::absolute(b, ec).lexically_normal();
}

OutputFiles::~OutputFiles() {
  if (committed_) return;
  for (const auto& o : outputs_) std::remove(o.temp.c_str());
}

void OutputFiles::add_input(const std::string& path, const std::string& what) { inputs_.push_back({path, what, ""}); }

std::string OutputFiles::add(const std::string& path, const std::string& what, bool create_folders) {
  check_output_path(path, what, create_folders);
  for (const auto& in : inputs_)
    if (same_file(path, in.path))
      fail(what, ": ", path, " is also an input (", in.what, "); refusing to overwrite it");
  for (const auto& o : outputs_)
    if (same_file(path, o.path)) fail(what, ": ", path, " is also the output of ", o.what);
  if (create_folders) {
    fs::path dir = fs::path(path).parent_path();
    std::error_code ec;
    if (!dir.empty()) fs::create_directories(dir, ec);
    if (ec) fail(what, ": cannot create the folder ", dir.string(), ": ", ec.message());
  }
  outputs_.push_back({path, what, temp_sibling(path)});
  return outputs_.back().temp;
}

namespace {

constexpr const char* kJournalHead = "facet journal 1\n";

struct Journal {
  long pid = 0;
  std::vector<std::pair<std::string, std::string>> moves;  ///< temporary, target: names in the journal's folder
};

// "facet journal 1\npid N\n" then NUL-terminated names, temporary then target (any byte but
// NUL and '/' may be in a name).
std::string journal_text(const Journal& j) {
  std::string t = kJournalHead;
  t += "pid " + std::to_string(j.pid) + "\n";
  for (const auto& [temp, target] : j.moves) {
    t += temp;
    t += '\0';
    t += target;
    t += '\0';
  }
  return t;
}

Journal parse_journal(const std::string& path, const std::string& t) {
  auto bad = [&](const std::string& why) -> Journal {
    fail(path, ": not a journal of an interrupted facet write (", why, "); remove it if no facet write runs there");
  };
  const std::string head = kJournalHead;
  if (t.compare(0, head.size(), head) != 0) return bad("its first line is not '" + head.substr(0, head.size() - 1) + "'");
  size_t at = head.size();
  const size_t nl = t.find('\n', at);
  if (nl == std::string::npos || t.compare(at, 4, "pid ") != 0) return bad("no pid line");
  Journal j;
  char* end = nullptr;
  j.pid = std::strtol(t.c_str() + at + 4, &end, 10);
  if (j.pid <= 0 || end != t.c_str() + nl) return bad("a bad pid line");
  at = nl + 1;
  std::vector<std::string> names;
  while (at < t.size()) {
    const size_t z = t.find('\0', at);
    if (z == std::string::npos) return bad("a name without its end");
    names.push_back(t.substr(at, z - at));
    at = z + 1;
  }
  if (names.empty() || names.size() % 2) return bad("an odd number of names");
  for (size_t i = 0; i < names.size(); i += 2) {
    for (const auto& n : {names[i], names[i + 1]})
      if (n.empty() || n == "." || n == ".." || n.find('/') != std::string::npos)
        return bad("a name that is not a file of its folder");
    if (!is_temp_sibling_name(names[i])) return bad("'" + names[i] + "' is not a temporary name");
    j.moves.emplace_back(names[i], names[i + 1]);
  }
  return j;
}

}  // namespace

bool finish_journal(const std::string& journal) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(journal, ec))) return false;
  std::ifstream in(journal, std::ios::binary);
  if (!in) fail(journal, ": cannot read the journal of an interrupted facet write");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const Journal j = parse_journal(journal, text);
  if (j.pid != ::getpid() && process_running(j.pid)) return false;
  const fs::path dir = fs::path(journal).parent_path();
  for (const auto& [temp, target] : j.moves) {
    if (!fs::exists(fs::symlink_status(dir / temp, ec))) continue;  // moved before the kill
    fs::rename(dir / temp, dir / target, ec);
    if (ec)
      fail(journal, ": cannot complete the interrupted write of ", (dir / target).string(), " (", ec.message(), ")");
  }
  if (std::remove(journal.c_str()) != 0)
    fail(journal, ": cannot remove the journal of a completed write (", std::strerror(errno), ")");
  return true;
}

void OutputFiles::commit_journaled(const std::string& journal) {
  if (outputs_.empty()) fail(journal, ": a journaled commit of no outputs");
  std::error_code aec;
  const fs::path dir = fs::absolute(journal, aec).parent_path();
  Journal j;
  j.pid = ::getpid();
  for (const auto& o : outputs_) {
    std::error_code ec;
    if (fs::absolute(o.path, ec).parent_path() != dir)
      fail(o.what, ": ", o.path, " is not in the folder of the journal ", journal);
    if (!fs::is_regular_file(o.temp, ec)) fail(o.what, ": ", o.path, " was not written");
    if (fs::is_directory(o.path, ec)) fail(o.what, ": ", o.path, " is a folder; expected a file name");
    j.moves.emplace_back(fs::path(o.temp).filename().string(), fs::path(o.path).filename().string());
  }
  finish_journal(journal);  // one a killed writer left: its pair first (ours then replaces it)
  std::error_code ec;
  if (fs::exists(fs::symlink_status(journal, ec)))
    fail(outputs_.front().what, ": ", outputs_.front().path, ": another facet process is writing it (its journal ", journal,
         " is there)");
  write_text_file_atomic(journal, journal_text(j));  // the commit point
  committed_ = true;  // from here the journal owns the temporaries
  finish_journal(journal);
}

void OutputFiles::commit() {
  for (const auto& o : outputs_) {
    std::error_code ec;
    if (!fs::is_regular_file(o.temp, ec)) fail(o.what, ": ", o.path, " was not written");
    if (fs::is_directory(o.path, ec)) fail(o.what, ": ", o.path, " is a folder; expected a file name");
  }
  for (const auto& o : outputs_) {
    std::error_code ec;
    fs::rename(o.temp, o.path, ec);
    if (ec) fail(o.what, ": cannot move the written file into place at ", o.path, ": ", ec.message());
  }
  committed_ = true;
}

}  // namespace facet::render
