#pragma once
// Crash-safe file writes. Checkpoints and results are written here so that a run killed mid-write
// (out of time, out of memory, Ctrl-C) leaves either the old file or the new one, never a torn one.
#include <cstddef>
#include <string>
#include <string_view>

namespace nerp {

// Replaces the file at `path` with `size` bytes from `data`.
//   requires: the folder of `path` exists and is writable; `data` points at `size` bytes
//             (may be null when size == 0).
//   ensures:  on return `path` holds exactly the new bytes, durably (file and folder fsynced).
//             Readers see the old content or the new, never a mix: the bytes go to
//             "<path>.tmp.<pid>" in the same folder, which is fsynced and renamed over `path`.
//   throws:   nerp::Error "<path>: <step> failed: <strerror>"; the temp file is removed.
void atomic_write(const std::string& path, const void* data, std::size_t size);
void atomic_write(const std::string& path, std::string_view data);

// Reads a whole file into memory (binary; text files come back byte for byte).
//   throws: nerp::Error "<path>: cannot open: <strerror>" (or "cannot read") on failure.
std::string read_file(const std::string& path);

}  // namespace nerp
