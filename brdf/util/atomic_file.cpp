// Atomic file writes (see atomic_file.h).
#include "brdf/util/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "brdf/util/error.h"

namespace facet {

std::string temp_sibling(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  std::filesystem::path p(path);
  std::string name = ".";  // (appended, not "." + ...: GCC 12 warns falsely of an overlap there)
  name += p.stem().string() + ".tmp" + std::to_string(::getpid()) + "-" + std::to_string(counter++) +
          p.extension().string();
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

namespace fs = std::filesystem;

StagedFolder::StagedFolder(const std::string& final_dir, Others others, const std::string& label)
    : final_(folder_path(final_dir)), label_(label), others_(others) {
  remove_stale_stages(final_);
  stage_ = temp_sibling(final_);
  std::error_code ec;
  fs::create_directories(stage_, ec);
  if (ec) fail(label_, ": cannot create the staging folder ", stage_, " beside ", final_, ": ", ec.message());
}

StagedFolder::~StagedFolder() {
  std::error_code ec;
  if (!stage_.empty()) fs::remove_all(stage_, ec);
}

std::string StagedFolder::folder_path(const std::string& dir) {
  fs::path f = fs::absolute(dir).lexically_normal();
  if (f.filename().empty()) f = f.parent_path();
  return f.string();
}

void StagedFolder::commit() {
  std::error_code ec;
  if (fs::exists(final_, ec)) {
    if (others_ == Others::Keep)
      for (const auto& e : fs::directory_iterator(final_, ec)) {
        const fs::path to = fs::path(stage_) / e.path().filename();
        if (fs::exists(to)) continue;  // written by this run: the new one
        fs::copy(e.path(), to, fs::copy_options::recursive | fs::copy_options::create_hard_links, ec);
        if (ec) {  // a file system without hard links: a copy
          ec.clear();
          fs::copy(e.path(), to, fs::copy_options::recursive, ec);
        }
        if (ec) fail(label_, ": ", final_, ": cannot carry ", e.path().string(), " over to the new outputs (", ec.message(), ")");
      }
    if (::renameat2(AT_FDCWD, stage_.c_str(), AT_FDCWD, final_.c_str(), RENAME_EXCHANGE) != 0) {
      // No RENAME_EXCHANGE here: move the old folder aside, then the new one in.
      const std::string old = temp_sibling(final_);
      if (std::rename(final_.c_str(), old.c_str()) != 0 || std::rename(stage_.c_str(), final_.c_str()) != 0)
        fail(label_, ": ", final_, ": cannot put the new outputs in place (", std::strerror(errno), "); they are in ", stage_);
      stage_ = old;
    }
    // stage_ now names the previous outputs: the destructor removes them.
  } else {
    if (std::rename(stage_.c_str(), final_.c_str()) != 0)
      fail(label_, ": ", final_, ": cannot put the new outputs in place (", std::strerror(errno), "); they are in ", stage_);
    stage_.clear();
  }
}

/// (A killed process whose parent has not reaped it yet is a zombie: gone all the same.)
bool process_running(long pid) {
  if (::kill(pid, 0) != 0 && errno == ESRCH) return false;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const size_t paren = text.rfind(')');  // "PID (NAME) STATE ...": the name may hold spaces
  if (paren == std::string::npos || paren + 2 >= text.size()) return true;  // no /proc: take it as running
  const char state = text[paren + 2];
  return state != 'Z' && state != 'X';
}

namespace {

/// The temp siblings of `f` (folders or files) whose process is gone, removed: temp_sibling's
/// names for it, ".STEM.tmpPID-N" then the extension, and the temporaries of those temporaries
/// ("..STEM.tmpPID-N.tmpPID-M.EXT": an image writer's own, beside an output's temporary).
size_t remove_stale_siblings(const fs::path& f, bool folders) {
  std::string head = ".";  // (appended: see temp_sibling)
  head += f.stem().string() + ".tmp";
  const std::string nested = "." + head;
  const std::string ext = f.extension().string();
  std::error_code ec;
  size_t removed = 0;
  for (const auto& e : fs::directory_iterator(f.parent_path(), ec)) {
    const std::string n = e.path().filename().string();
    const size_t h = n.compare(0, head.size(), head) == 0 ? head.size() : n.compare(0, nested.size(), nested) == 0 ? nested.size() : 0;
    if (h == 0 || n.size() <= h + ext.size() || n.compare(n.size() - ext.size(), ext.size(), ext) != 0 ||
        !is_temp_sibling_name(n) || e.is_directory(ec) != folders)
      continue;
    const long pid = std::strtol(n.c_str() + h, nullptr, 10);
    if (pid <= 0 || process_running(pid)) continue;
    std::error_code rm;
    fs::remove_all(e.path(), rm);
    removed += !rm;
  }
  return removed;
}

}  // namespace

size_t remove_stale_stages(const std::string& final_dir) {
  return remove_stale_siblings(fs::path(StagedFolder::folder_path(final_dir)), true);
}

size_t remove_stale_temp_files(const std::string& path) {
  std::error_code ec;
  fs::path f = fs::absolute(path, ec);
  return remove_stale_siblings(f, false);
}

void write_file_atomic(const std::string& path, const void* data, size_t size) {
  AtomicFile f(path);
  f.write(data, size);
  f.commit();
}

}  // namespace facet
