// Fuzz target: the safetensors reader (core/safetensors.h parse, what every model, checkpoint
// and pairs file goes through), then the conversion of every tensor it accepted. Any input may
// be refused with nerp::Error; nothing may crash, leak or read out of bounds.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "core/safetensors.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const nerp::safetensors::File f = nerp::safetensors::parse(bytes, "fuzz.safetensors");
    for (const auto& [name, t] : f.tensors) {
      const std::int64_t n = t.numel();
      if (n > 0 && n < (1 << 20)) (void)nerp::safetensors::to_matrix<float>(t, 1, n, name);
    }
  } catch (const nerp::Error&) {
  }
  return 0;
}
