// Helpers shared by the fuzz targets: a private scratch folder (in /dev/shm when there is one:
// the parsers that take a path read the input from a file there) and writing the input to it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace facet::fuzz {

/// A folder of this process's own, created on first use (removed at exit).
const std::string& scratch_dir();
/// Write bytes to scratch_dir()/name, replacing what was there; returns the path.
std::string write_input(const std::string& name, const void* data, size_t size);

}  // namespace facet::fuzz
