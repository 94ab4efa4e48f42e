#pragma once
// SHA-256 (FIPS 180-4) of byte streams and files: the dataset manifest's per-shard checksum.
// Written here because no hashing library is among nerp's dependencies.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace nerp::sim {

class Sha256 {
 public:
  Sha256();
  // Feeds `size` bytes. requires: data points at size bytes (may be null when size == 0).
  void update(const void* data, std::size_t size);
  // The digest as 64 lowercase hex digits. The object must not be updated afterwards.
  std::string hex_digest();

 private:
  void compress(const std::uint8_t* block);  // one 64-byte block
  std::array<std::uint32_t, 8> h_;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t total_bytes_ = 0;
};

// SHA-256 of a whole file, read in 1 MiB pieces (bounded memory).
//   throws: nerp::Error "<path>: cannot open: ..." when the file cannot be read.
std::string sha256_file(const std::string& path);

}  // namespace nerp::sim
