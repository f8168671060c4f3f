// gnuplot runner and file helpers (see gnuplot.h).
#include "analysis/compare/gnuplot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "brdf/util/error.h"

extern char** environ;

namespace facet::analysis {

namespace fs = std::filesystem;

namespace {

std::string tail_of_file(const std::string& path, size_t max_chars) {
  std::ifstream in(path, std::ios::binary);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (s.size() > max_chars) s = "..." + s.substr(s.size() - max_chars);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

ScratchDir::ScratchDir(const std::string& prefix) {
  std::string templ = (fs::temp_directory_path() / (prefix + "-XXXXXX")).string();
  std::vector<char> buf(templ.begin(), templ.end());
  buf.push_back('\0');
  if (!mkdtemp(buf.data())) fail(templ, ": cannot create a temporary folder: ", std::strerror(errno));
  path_ = buf.data();
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}


std::string gnuplot_path(const std::string& path) {
  if (path.find_first_of("\n\r") != std::string::npos)
    fail(path, ": a path for gnuplot may not contain a line break");
  std::string out = "'";
  for (char c : path) out += c == '\'' ? std::string("''") : std::string(1, c);  // gnuplot's own escape
  return out + "'";
}

std::string gnuplot_text(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

void run_gnuplot(const std::string& script, const std::string& set_commands) {
  const char* env = std::getenv("FACET_GNUPLOT");
  std::string exe = env && *env ? env : "gnuplot";
  std::vector<std::string> args{exe};
  if (!set_commands.empty()) {
    args.push_back("-e");
    args.push_back(set_commands);
  }
  args.push_back(script);
  std::string command;
  for (const auto& a : args) command += (command.empty() ? "" : " ") + a;

  ScratchDir log_dir("facet-gnuplot-log");
  std::string log = log_dir.path() + "/output.txt";
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  int rc = posix_spawnp(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0)
    fail("cannot run `", command, "`: ", std::strerror(rc),
         rc == ENOENT ? " (gnuplot is not installed: run ./scripts/setup-deps.sh, or apt-get "
                        "install gnuplot-nox; or point $FACET_GNUPLOT at it)"
                      : "");
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) fail("`", command, "`: waitpid failed: ", std::strerror(errno));
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
    fail("cannot run `", command, "`: not found (gnuplot is not installed: run "
         "./scripts/setup-deps.sh, or apt-get install gnuplot-nox)");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    fail("`", command, "` failed (",
         WIFEXITED(status) ? str("exit status ", WEXITSTATUS(status))
                           : str("signal ", WIFSIGNALED(status) ? WTERMSIG(status) : 0),
         "): ", tail_of_file(log, 800));
}

void run_gnuplot_to_png(const std::string& script, const std::string& png_path,
                        const std::string& pre) {
  std::error_code ec;
  fs::path folder = fs::absolute(png_path).parent_path();
  if (!fs::is_directory(folder, ec)) fail(png_path, ": folder ", folder.string(), " does not exist");
  std::string tmp = temp_sibling(png_path);
  std::string cmds = pre.empty() ? "" : pre + "; ";
  cmds += "outfile=" + gnuplot_path(fs::absolute(tmp).string());
  try {
    run_gnuplot(script, cmds);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  if (!fs::is_regular_file(tmp, ec) || fs::file_size(tmp, ec) == 0) {
    std::remove(tmp.c_str());
    fail(png_path, ": gnuplot (", script, ") ran but wrote no image");
  }
  fs::rename(tmp, png_path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    fail(png_path, ": cannot move the plot into place: ", ec.message());
  }
}

}  // namespace facet::analysis
