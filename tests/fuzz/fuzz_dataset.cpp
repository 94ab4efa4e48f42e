// Fuzz target: opening a dataset folder (sim/dataset_reader.h) from a damaged manifest.json and
// shard. The input is the manifest's text, then a line "%%" and the bytes of shard-00000.h5;
// they are written to a fresh folder and opened with every shard's SHA-256 checked, then every
// problem is loaded. A shard reaches HDF5 only once its size and SHA-256 match the manifest, so
// this covers the manifest reader and every check in front of HDF5. Any input may be refused
// with nerp::Error; nothing may crash or leak.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "core/atomic_file.h"
#include "core/error.h"
#include "sim/dataset_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t split = input.find("\n%%\n");
  static const fs::path dir =
      fs::temp_directory_path() / ("nerp-fuzz-dataset-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  nerp::atomic_write((dir / "manifest.json").string(), input.substr(0, split));
  if (split != std::string::npos)
    nerp::atomic_write((dir / "shard-00000.h5").string(), input.substr(split + 4));
  try {
    nerp::sim::DatasetReader reader(dir.string(), /*verify_checksums=*/true);
    for (std::int64_t i = 0; i < reader.size() && i < 16; ++i) (void)reader.load(i);
  } catch (const nerp::Error&) {
  }
  return 0;
}
