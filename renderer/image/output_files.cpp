// Checked, all-or-nothing outputs (see output_files.h).
#include "renderer/image/output_files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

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
