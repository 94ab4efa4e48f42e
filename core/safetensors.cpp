#include "core/safetensors.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/half.h"

// Tensor bytes are copied straight from and to memory, which is only right on little-endian hosts.
static_assert(std::endian::native == std::endian::little, "safetensors I/O assumes little-endian");

namespace nerp::safetensors {
namespace {

using json = nlohmann::json;

// The Python library refuses headers over 100 MB; so do we, before allocating or parsing them.
constexpr std::uint64_t kMaxHeaderBytes = 100'000'000;

struct DTypeInfo {
  DType dtype;
  const char* name;
  std::size_t size;
};
constexpr DTypeInfo kDTypes[] = {{DType::F16, "F16", 2}, {DType::F32, "F32", 4},
                                 {DType::F64, "F64", 8}, {DType::I32, "I32", 4},
                                 {DType::I64, "I64", 8}, {DType::U8, "U8", 1}};

const DTypeInfo* find_dtype(const std::string& name) {
  for (const auto& d : kDTypes)
    if (name == d.name) return &d;
  return nullptr;
}

std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

std::string offsets_text(std::uint64_t begin, std::uint64_t end) {
  return "[" + std::to_string(begin) + ", " + std::to_string(end) + "]";
}

// Element count, or nullopt-like -1 when a dimension is negative or the product overflows.
std::int64_t checked_numel(const std::vector<std::int64_t>& shape) {
  std::int64_t n = 1;
  for (std::int64_t d : shape) {
    if (d < 0) return -1;
    if (d != 0 && n > std::numeric_limits<std::int64_t>::max() / d) return -1;
    n *= d;
  }
  return n;
}

// ---- reading -------------------------------------------------------------------------------

struct Entry {
  std::string name;
  Tensor tensor;
  std::uint64_t begin = 0, end = 0;
};

std::uint64_t read_u64_le(const char* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

std::map<std::string, std::string> parse_metadata(const std::string& path, const json& meta) {
  if (!meta.is_object())
    throw Error(path + ": __metadata__ must be a JSON object of strings, got " + meta.type_name());
  std::map<std::string, std::string> out;
  for (const auto& [key, value] : meta.items()) {
    if (!value.is_string())
      throw Error(path + ": __metadata__ value for '" + key + "' is not a string (got " +
                  value.type_name() + ")");
    out[key] = value.get<std::string>();
  }
  return out;
}

// Validates one header entry against the format and the size of the data section.
Entry parse_entry(const std::string& path, const std::string& name, const json& info,
                  std::uint64_t data_bytes) {
  const std::string where = path + ": tensor '" + name + "'";
  if (!info.is_object()) throw Error(where + ": header entry is not a JSON object");
  Entry e;
  e.name = name;

  const auto dt = info.find("dtype");
  if (dt == info.end() || !dt->is_string()) throw Error(where + ": missing or non-string dtype");
  const DTypeInfo* dinfo = find_dtype(dt->get<std::string>());
  if (!dinfo)
    throw Error(where + ": unknown dtype '" + dt->get<std::string>() +
                "' (nerp reads F16, F32, F64, I32, I64, U8)");
  e.tensor.dtype = dinfo->dtype;

  const auto sh = info.find("shape");
  if (sh == info.end() || !sh->is_array()) throw Error(where + ": missing or non-array shape");
  for (const auto& d : *sh) {
    if (!d.is_number_integer()) throw Error(where + ": shape " + sh->dump() + " is not integers");
    e.tensor.shape.push_back(d.get<std::int64_t>());
  }
  const std::int64_t numel = checked_numel(e.tensor.shape);
  if (numel < 0)
    throw Error(where + ": invalid shape " + shape_text(e.tensor.shape) +
                " (negative dimension or too many elements)");

  const auto off = info.find("data_offsets");
  if (off == info.end() || !off->is_array() || off->size() != 2 ||
      !(*off)[0].is_number_unsigned() || !(*off)[1].is_number_unsigned())
    throw Error(where + ": data_offsets must be two non-negative integers, got " +
                (off == info.end() ? std::string("nothing") : off->dump()));
  e.begin = (*off)[0].get<std::uint64_t>();
  e.end = (*off)[1].get<std::uint64_t>();
  if (e.begin > e.end || e.end > data_bytes)
    throw Error(where + ": data_offsets " + offsets_text(e.begin, e.end) +
                " out of range of the data section (" + std::to_string(data_bytes) + " bytes)");
  // numel <= data_bytes here unless the shape is wrong, so the product cannot overflow below.
  const std::uint64_t want = static_cast<std::uint64_t>(numel) <= data_bytes
                                 ? static_cast<std::uint64_t>(numel) * dinfo->size
                                 : std::numeric_limits<std::uint64_t>::max();
  if (e.end - e.begin != want)
    throw Error(where + ": data_offsets " + offsets_text(e.begin, e.end) + " do not match shape " +
                shape_text(e.tensor.shape) + " of " + dinfo->name + " (" +
                (want == std::numeric_limits<std::uint64_t>::max() ? std::string("too many")
                                                                   : std::to_string(want)) +
                " bytes)");
  return e;
}

// safetensors requires the tensors to tile the data section exactly: sorted by offset, each
// starting where the previous ended, the last ending at the end of the file.
void check_tiling(const std::string& path, std::vector<Entry>& entries, std::uint64_t data_bytes) {
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.begin != b.begin ? a.begin < b.begin : a.end < b.end;
  });
  std::uint64_t pos = 0;
  const Entry* prev = nullptr;
  for (const Entry& e : entries) {
    if (e.begin < pos)
      throw Error(path + ": tensor '" + e.name + "': data_offsets " + offsets_text(e.begin, e.end) +
                  " overlap tensor '" + prev->name + "' " + offsets_text(prev->begin, prev->end));
    if (e.begin > pos)
      throw Error(path + ": tensor '" + e.name + "': data_offsets " + offsets_text(e.begin, e.end) +
                  " leave a gap of " + std::to_string(e.begin - pos) + " bytes before it");
    pos = e.end;
    prev = &e;
  }
  if (pos != data_bytes)
    throw Error(path + ": data_offsets cover " + std::to_string(pos) + " of the " +
                std::to_string(data_bytes) + " data bytes (file has trailing bytes)");
}

// ---- matrix conversion ---------------------------------------------------------------------

template <typename Src, typename T>
void copy_cast(const std::uint8_t* bytes, std::size_t n, T* out) {
  for (std::size_t i = 0; i < n; ++i) {
    Src v;
    std::memcpy(&v, bytes + i * sizeof(Src), sizeof(Src));
    out[i] = static_cast<T>(v);
  }
}

// Integer dtypes hold counts and indices; a fractional or out-of-range value is a caller bug.
template <typename Dst, typename T>
void store_integers(const T* in, std::size_t n, std::uint8_t* bytes, const char* dtype) {
  for (std::size_t i = 0; i < n; ++i) {
    const T v = in[i];
    // The upper bound is exclusive as a power of two: max() itself may not be representable in T.
    const double hi = std::ldexp(1.0, std::numeric_limits<Dst>::digits);
    if (!(v == std::trunc(v)) || static_cast<double>(v) < std::numeric_limits<Dst>::min() ||
        static_cast<double>(v) >= hi)
      throw Error("safetensors::from_matrix: element " + std::to_string(i) + " = " +
                  std::to_string(static_cast<double>(v)) + " is not representable as " + dtype);
    const Dst d = static_cast<Dst>(v);
    std::memcpy(bytes + i * sizeof(Dst), &d, sizeof(Dst));
  }
}

}  // namespace

const char* dtype_name(DType d) {
  for (const auto& i : kDTypes)
    if (i.dtype == d) return i.name;
  throw Error("safetensors: invalid DType value " + std::to_string(static_cast<int>(d)));
}

std::size_t dtype_size(DType d) {
  for (const auto& i : kDTypes)
    if (i.dtype == d) return i.size;
  throw Error("safetensors: invalid DType value " + std::to_string(static_cast<int>(d)));
}

std::int64_t Tensor::numel() const {
  const std::int64_t n = checked_numel(shape);
  NERP_CHECK(n >= 0, "safetensors::Tensor: invalid shape " + shape_text(shape));
  return n;
}

void write(const std::string& path, const File& file) {
  // The header is nlohmann's compact dump: keys sorted, no spaces. Data follows in name order
  // (std::map order), each tensor starting where the previous ended.
  json header = json::object();
  std::uint64_t offset = 0;
  for (const auto& [name, t] : file.tensors) {
    NERP_CHECK(!name.empty() && name != "__metadata__",
               path + ": invalid tensor name '" + name + "'");
    const std::int64_t numel = checked_numel(t.shape);
    NERP_CHECK(numel >= 0, path + ": tensor '" + name + "': invalid shape " + shape_text(t.shape));
    const std::uint64_t bytes = static_cast<std::uint64_t>(numel) * dtype_size(t.dtype);
    NERP_CHECK(t.data.size() == bytes,
               path + ": tensor '" + name + "': " + std::to_string(t.data.size()) +
                   " data bytes, but shape " + shape_text(t.shape) + " of " + dtype_name(t.dtype) +
                   " needs " + std::to_string(bytes));
    header[name] = {{"dtype", dtype_name(t.dtype)},
                    {"shape", t.shape},
                    {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
  }
  if (!file.metadata.empty()) header["__metadata__"] = file.metadata;

  std::string text;
  try {
    text = header.dump();
  } catch (const json::exception& e) {  // names and metadata must be valid UTF-8
    throw Error(path + ": cannot encode the header: " + e.what());
  }
  // Pad with spaces (valid JSON whitespace) so the data starts 8-byte aligned, as the Python
  // library does; readers can then map F64/I64 data in place.
  text.append((8 - text.size() % 8) % 8, ' ');

  std::string buf;
  buf.reserve(8 + text.size() + offset);
  const std::uint64_t n = text.size();
  buf.append(reinterpret_cast<const char*>(&n), 8);
  buf += text;
  for (const auto& [name, t] : file.tensors)
    buf.append(reinterpret_cast<const char*>(t.data.data()), t.data.size());
  atomic_write(path, buf);
}

File read(const std::string& path) { return parse(read_file(path), path); }

File parse(const std::string& bytes, const std::string& path) {
  if (bytes.size() < 8)
    throw Error(path + ": truncated file (" + std::to_string(bytes.size()) +
                " bytes; the 8-byte header length alone needs 8)");
  const std::uint64_t header_len = read_u64_le(bytes.data());
  if (header_len > bytes.size() - 8)
    throw Error(path + ": header length " + std::to_string(header_len) + " is larger than the " +
                std::to_string(bytes.size() - 8) +
                " bytes after it (truncated or not safetensors)");
  if (header_len > kMaxHeaderBytes)
    throw Error(path + ": header length " + std::to_string(header_len) + " exceeds the " +
                std::to_string(kMaxHeaderBytes) + "-byte limit");

  json header;
  try {
    header = json::parse(bytes.begin() + 8, bytes.begin() + 8 + static_cast<long>(header_len));
  } catch (const json::exception& e) {
    throw Error(path + ": invalid JSON header: " + e.what());
  }
  if (!header.is_object())
    throw Error(path + ": invalid JSON header: expected an object, got " + header.type_name());

  const std::uint64_t data_bytes = bytes.size() - 8 - header_len;
  const char* data = bytes.data() + 8 + header_len;
  File out;
  std::vector<Entry> entries;
  for (const auto& [name, info] : header.items()) {
    if (name == "__metadata__") {
      out.metadata = parse_metadata(path, info);
      continue;
    }
    entries.push_back(parse_entry(path, name, info, data_bytes));
  }
  check_tiling(path, entries, data_bytes);
  for (Entry& e : entries) {
    e.tensor.data.assign(data + e.begin, data + e.end);
    out.tensors.emplace(e.name, std::move(e.tensor));
  }
  return out;
}

template <typename T>
Tensor from_matrix(const MatT<T>& m, std::vector<std::int64_t> shape, DType dtype) {
  if (shape.empty()) shape = {m.rows(), m.cols()};
  const std::int64_t numel = checked_numel(shape);
  NERP_CHECK(numel == m.size(), "safetensors::from_matrix: shape " + shape_text(shape) + " has " +
                                    std::to_string(numel) + " elements, matrix " + shape_str(m) +
                                    " has " + std::to_string(m.size()));
  Tensor t;
  t.dtype = dtype;
  t.shape = std::move(shape);
  const std::size_t n = static_cast<std::size_t>(m.size());
  t.data.resize(n * dtype_size(dtype));
  const T* src = m.data();  // row-major, so this is C order
  std::uint8_t* dst = t.data.data();
  switch (dtype) {
    case DType::F16:
      for (std::size_t i = 0; i < n; ++i) {
        const std::uint16_t h = float_to_half(static_cast<float>(src[i]));
        std::memcpy(dst + 2 * i, &h, 2);
      }
      break;
    case DType::F32:
      for (std::size_t i = 0; i < n; ++i) {
        const float f = static_cast<float>(src[i]);
        std::memcpy(dst + 4 * i, &f, 4);
      }
      break;
    case DType::F64:
      for (std::size_t i = 0; i < n; ++i) {
        const double d = static_cast<double>(src[i]);
        std::memcpy(dst + 8 * i, &d, 8);
      }
      break;
    case DType::I32:
      store_integers<std::int32_t>(src, n, dst, "I32");
      break;
    case DType::I64:
      store_integers<std::int64_t>(src, n, dst, "I64");
      break;
    case DType::U8:
      store_integers<std::uint8_t>(src, n, dst, "U8");
      break;
  }
  return t;
}

template <typename T>
MatT<T> to_matrix(const Tensor& t, Index rows, Index cols, const std::string& name) {
  const std::int64_t numel = checked_numel(t.shape);
  if (numel < 0 || rows < 0 || cols < 0 || numel != rows * cols)
    throw ShapeError("tensor '" + name + "': shape " + shape_text(t.shape) + " (" +
                     std::to_string(numel) + " elements) does not fit the expected " +
                     shape_str(rows, cols));
  const std::size_t n = static_cast<std::size_t>(numel);
  if (t.data.size() != n * dtype_size(t.dtype))
    throw Error("tensor '" + name + "': " + std::to_string(t.data.size()) +
                " data bytes, but shape " + shape_text(t.shape) + " of " + dtype_name(t.dtype) +
                " needs " + std::to_string(n * dtype_size(t.dtype)));
  MatT<T> m(rows, cols);
  const std::uint8_t* src = t.data.data();
  switch (t.dtype) {
    case DType::F16:
      for (std::size_t i = 0; i < n; ++i) {
        std::uint16_t h;
        std::memcpy(&h, src + 2 * i, 2);
        m.data()[i] = static_cast<T>(half_to_float(h));
      }
      break;
    case DType::F32:
      copy_cast<float>(src, n, m.data());
      break;
    case DType::F64:
      copy_cast<double>(src, n, m.data());
      break;
    case DType::I32:
      copy_cast<std::int32_t>(src, n, m.data());
      break;
    case DType::I64:
      copy_cast<std::int64_t>(src, n, m.data());
      break;
    case DType::U8:
      copy_cast<std::uint8_t>(src, n, m.data());
      break;
  }
  return m;
}

template Tensor from_matrix<float>(const MatT<float>&, std::vector<std::int64_t>, DType);
template Tensor from_matrix<double>(const MatT<double>&, std::vector<std::int64_t>, DType);
template MatT<float> to_matrix<float>(const Tensor&, Index, Index, const std::string&);
template MatT<double> to_matrix<double>(const Tensor&, Index, Index, const std::string&);

}  // namespace nerp::safetensors
