// The memory budget (see memory.h).
#include "brdf/util/memory.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "brdf/util/error.h"

namespace facet {

namespace {

/// The first number of a file's first line ("max" or a missing file: none).
bool read_number(const std::string& path, uint64_t& out) {
  std::ifstream in(path);
  std::string s;
  if (!(in >> s) || s.empty() || !std::isdigit(static_cast<unsigned char>(s[0]))) return false;
  out = std::strtoull(s.c_str(), nullptr, 10);
  return true;
}

/// This process's cgroup (v2) folder, from /proc/self/cgroup's "0::/path" line.
std::string cgroup_dir() {
  std::ifstream in("/proc/self/cgroup");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("0::", 0) == 0) return "/sys/fs/cgroup" + line.substr(3);
  return {};
}

/// Virtual memory size of this process now (/proc/self/statm's first field, in pages).
uint64_t address_space_used() {
  std::ifstream in("/proc/self/statm");
  uint64_t pages = 0;
  in >> pages;
  return pages * uint64_t(sysconf(_SC_PAGESIZE));
}

}  // namespace

MemoryBudget memory_budget() {
  MemoryBudget b{std::numeric_limits<uint64_t>::max(), "no limit known"};
  auto take = [&](uint64_t bytes, std::string source) {
    if (bytes < b.bytes) b = {bytes, std::move(source)};
  };
  bool machine = false;
  {
    std::ifstream in("/proc/meminfo");
    std::string key;
    uint64_t kb = 0;
    std::string unit;
    while (in >> key >> kb) {
      std::getline(in, unit);
      if (key == "MemAvailable:") {
        take(kb * 1024, "MemAvailable in /proc/meminfo");
        machine = true;
        break;
      }
    }
  }
  if (!machine) {
    const long pages = sysconf(_SC_AVPHYS_PAGES), size = sysconf(_SC_PAGESIZE);
    if (pages > 0 && size > 0) take(uint64_t(pages) * uint64_t(size), "the available physical pages (sysconf)");
  }
  const std::string cg = cgroup_dir();
  uint64_t max = 0, current = 0;
  if (!cg.empty() && read_number(cg + "/memory.max", max) && read_number(cg + "/memory.current", current))
    take(max > current ? max - current : 0, str("the cgroup's limit less its use (", cg, "/memory.max)"));
  struct rlimit rl{};
  if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY) {
    const uint64_t used = address_space_used();
    take(rl.rlim_cur > used ? uint64_t(rl.rlim_cur) - used : 0, "the address-space limit (ulimit -v) less what is mapped");
  }
  if (const char* env = std::getenv("FACET_MEMORY_LIMIT"); env && *env) {
    char* end = nullptr;
    double v = std::strtod(env, &end);
    const std::string unit = end ? std::string(end) : std::string();
    const double scale = unit.empty() ? 1 : unit == "K" || unit == "k" ? 1e3 : unit == "M" ? 1e6 : unit == "G" ? 1e9 : -1;
    if (!(v >= 0) || scale < 0)
      fail("FACET_MEMORY_LIMIT: expected a byte count, optionally with a K, M or G suffix (like 8G), found '", env, "'");
    take(uint64_t(v * scale), str("FACET_MEMORY_LIMIT=", env));
  }
  return b;
}

std::string format_bytes(uint64_t bytes) {
  char buf[32];
  const double b = double(bytes);
  if (b >= 1e9) std::snprintf(buf, sizeof buf, "%.1f GB", b / 1e9);
  else if (b >= 1e6) std::snprintf(buf, sizeof buf, "%.0f MB", b / 1e6);
  else if (b >= 1e3) std::snprintf(buf, sizeof buf, "%.0f kB", b / 1e3);
  else std::snprintf(buf, sizeof buf, "%.0f B", b);
  return buf;
}

void require_memory(uint64_t bytes, const std::string& what) {
  const MemoryBudget b = memory_budget();
  if (bytes > b.bytes)
    fail(what, " needs ", format_bytes(bytes), " of memory; ", format_bytes(b.bytes), " is available (",
         b.source, ")");
}

}  // namespace facet
