#pragma once
// safetensors I/O: 8-byte little-endian header length, a JSON header
// {"name": {"dtype": "F32", "shape": [..], "data_offsets": [begin, end]}, "__metadata__": {..}},
// then the raw little-endian bytes. PyTorch users load our weights with safetensors.torch.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/tensor.h"

namespace nerp::safetensors {

enum class DType { F16, F32, F64, I32, I64, U8 };

const char* dtype_name(DType d);  // "F32", ...
std::size_t dtype_size(DType d);  // bytes per element

struct Tensor {
  DType dtype = DType::F32;
  std::vector<std::int64_t> shape;  // C order, as PyTorch's
  std::vector<std::uint8_t> data;   // little-endian, size == numel * dtype_size
  std::int64_t numel() const;
};

struct File {
  std::map<std::string, std::string> metadata;  // "__metadata__" (string -> string)
  std::map<std::string, Tensor> tensors;
};

// Writes atomically (temp file in the same folder, fsync, rename). Throws nerp::Error naming
// the path on failure.
void write(const std::string& path, const File& file);
// Reads and validates (header length within file size, valid JSON, known dtypes, offsets
// contiguous and inside the data, sizes matching shapes). Every error names the path and the
// problem, e.g. "model.safetensors: tensor 'w': data_offsets [0, 12] do not match shape [2, 3]
// of F32 (24 bytes)".
File read(const std::string& path);
// The same checks on bytes in memory (read() is parse(read_file(path), path)); `path` names
// them in errors. The fuzz target tests/fuzz/fuzz_safetensors.cpp drives it.
File parse(const std::string& bytes, const std::string& path);

// Conversions between Eigen matrices and tensors. `shape` defaults to {rows, cols}; it may be any
// shape with the same element count (e.g. {cols} for a bias row). F32 and F64 are converted to
// T; F16 is widened. `name` is used in error messages.
template <typename T>
Tensor from_matrix(const MatT<T>& m, std::vector<std::int64_t> shape = {},
                   DType dtype = DType::F32);
template <typename T>
MatT<T> to_matrix(const Tensor& t, Index rows, Index cols, const std::string& name);

}  // namespace nerp::safetensors
