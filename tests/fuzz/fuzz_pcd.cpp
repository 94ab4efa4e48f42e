// Fuzz target: the PCD cloud reader (graph/cloud_file.h parse_pcd_cloud, what a robot's
// cloud.pcd frame goes through): header, ASCII, binary and LZF-compressed data. Any input may
// be refused with nerp::Error; nothing may crash, leak, read out of bounds or allocate what a
// header merely claims.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "graph/cloud_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const nerp::graph::CloudFile c = nerp::graph::parse_pcd_cloud(bytes, "fuzz.pcd");
    (void)c.points.sum();
  } catch (const nerp::Error&) {
  }
  return 0;
}
