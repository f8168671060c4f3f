// How much memory facet may use now, and refusing up front a request that needs more (a film,
// an image, a table) with what it needs against what there is, instead of std::bad_alloc later.
#pragma once

#include <cstdint>
#include <string>

namespace facet {

struct MemoryBudget {
  uint64_t bytes = 0;   ///< what may be allocated now
  std::string source;   ///< where that figure comes from ("MemAvailable in /proc/meminfo", ...)
};

/// The memory this process may allocate now: the least of the machine's available memory
/// (/proc/meminfo MemAvailable, or sysconf's available pages), the cgroup's limit less its use
/// (memory.max - memory.current, as a SLURM job or container sees), the address-space limit
/// (ulimit -v) and FACET_MEMORY_LIMIT (bytes, or with a K, M or G suffix) when set.
MemoryBudget memory_budget();

/// "1.2 GB", "340 MB", "12 kB": a byte count for a message.
std::string format_bytes(uint64_t bytes);

/// Fail unless `bytes` fit the memory budget: "<what> needs 24.7 GB of memory; 21.9 GB is
/// available (MemAvailable in /proc/meminfo)". `what` names the request and its file or key.
void require_memory(uint64_t bytes, const std::string& what);

}  // namespace facet
