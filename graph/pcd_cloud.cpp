// read_pcd_cloud (graph/cloud_file.h): PCL's PCD format, v0.7 (and v0.6 without VIEWPOINT).
#include <lzf.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "graph/cloud_file.h"

namespace nerp::graph {
namespace {

constexpr std::int64_t kMaxPoints = 100'000'000;

struct Field {
  std::string name;
  int size = 0, count = 1;
  char type = 'F';  // F float, U unsigned, I signed
  std::size_t offset =
      0;  // bytes into a point's record (binary), or the field's first value (ascii)
};

struct Header {
  std::vector<Field> fields;
  std::int64_t width = -1, height = -1, points = -1;
  std::string data;        // ascii | binary | binary_compressed
  std::size_t record = 0;  // bytes per point
  std::size_t values = 0;  // values per point (Σ count)
  std::size_t body = 0;    // byte offset of the data in the file
};

std::vector<std::string> words(const std::string& line) {
  std::istringstream s(line);
  std::vector<std::string> w;
  for (std::string t; s >> t;) w.push_back(t);
  return w;
}

std::int64_t integer(const std::string& path, const std::string& key, const std::string& v) {
  std::size_t used = 0;
  long long n = -1;
  try {
    n = std::stoll(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  NERP_CHECK(used == v.size() && n >= 0,
             path + ": header " + key + ": expected a count >= 0, got '" + v + "'");
  return n;
}

Header read_header(const std::string& path, const std::string& bytes) {
  Header h;
  std::vector<std::string> sizes, types, counts;
  std::size_t at = 0;
  while (h.data.empty()) {
    const std::size_t end = bytes.find('\n', at);
    NERP_CHECK(end != std::string::npos,
               path + ": the header ends before its DATA line (not a PCD file?)");
    const std::string line = bytes.substr(at, end - at);
    at = end + 1;
    const std::vector<std::string> w = words(line);
    if (w.empty() || w[0][0] == '#') continue;
    const std::string& key = w[0];
    const std::vector<std::string> rest(w.begin() + 1, w.end());
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS" || key == "COLUMNS") {
      for (const std::string& n : rest) h.fields.push_back({n});
    } else if (key == "SIZE") {
      sizes = rest;
    } else if (key == "TYPE") {
      types = rest;
    } else if (key == "COUNT") {
      counts = rest;
    } else if (key == "WIDTH" && rest.size() == 1) {
      h.width = integer(path, key, rest[0]);
    } else if (key == "HEIGHT" && rest.size() == 1) {
      h.height = integer(path, key, rest[0]);
    } else if (key == "POINTS" && rest.size() == 1) {
      h.points = integer(path, key, rest[0]);
    } else if (key == "DATA" && rest.size() == 1) {
      h.data = rest[0];
      NERP_CHECK(h.data == "ascii" || h.data == "binary" || h.data == "binary_compressed",
                 path + ": header DATA: expected ascii, binary or binary_compressed, got '" +
                     h.data + "'");
    } else {
      throw Error(path + ": header line '" + line + "' is not a PCD header line");
    }
  }
  h.body = at;
  const std::size_t n = h.fields.size();
  NERP_CHECK(n > 0, path + ": header FIELDS: missing or empty");
  NERP_CHECK(
      sizes.size() == n && types.size() == n,
      path + ": header SIZE and TYPE need one entry per field (" + std::to_string(n) + " FIELDS)");
  NERP_CHECK(counts.empty() || counts.size() == n,
             path + ": header COUNT needs one entry per field (" + std::to_string(n) + " FIELDS)");
  if (h.points < 0 && h.width >= 0 && h.height >= 0) h.points = h.width * h.height;
  NERP_CHECK(h.points >= 0, path + ": header POINTS (or WIDTH and HEIGHT) missing");
  // A camera frame has a few million points at most; a larger count is a broken header, and
  // reading it would first allocate the memory it claims.
  NERP_CHECK(h.points <= kMaxPoints, path + ": header POINTS " + std::to_string(h.points) +
                                         " exceeds " + std::to_string(kMaxPoints));
  NERP_CHECK(h.width < 0 || h.height < 0 || h.width * h.height == h.points,
             path + ": header WIDTH x HEIGHT = " + std::to_string(h.width * h.height) +
                 " but POINTS = " + std::to_string(h.points));
  for (std::size_t k = 0; k < n; ++k) {
    Field& f = h.fields[k];
    f.size = static_cast<int>(integer(path, "SIZE", sizes[k]));
    const std::int64_t count = counts.empty() ? 1 : integer(path, "COUNT", counts[k]);
    NERP_CHECK(count >= 1 && count <= 1000000, path + ": header COUNT of field " + f.name +
                                                   ": expected 1..1000000, got " + counts[k]);
    f.count = static_cast<int>(count);
    NERP_CHECK(
        types[k].size() == 1 && std::strchr("FUI", types[k][0]) != nullptr,
        path + ": header TYPE of field " + f.name + ": expected F, U or I, got '" + types[k] + "'");
    f.type = types[k][0];
    NERP_CHECK(f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8,
               path + ": header SIZE of field " + f.name + ": expected 1, 2, 4 or 8 bytes, got " +
                   sizes[k]);
    f.offset = h.data == "ascii" ? h.values : h.record;
    h.record += static_cast<std::size_t>(f.size) * static_cast<std::size_t>(f.count);
    h.values += static_cast<std::size_t>(f.count);
  }
  NERP_CHECK(h.record <= (1u << 20), path + ": header: a point of " + std::to_string(h.record) +
                                         " bytes (SIZE x COUNT summed) is beyond 1 MiB");
  return h;
}

const Field* find(const Header& h, const std::string& name) {
  for (const Field& f : h.fields)
    if (f.name == name) return &f;
  return nullptr;
}

// A value of type T from its bytes (little-endian as written on x86), as a double.
template <class T>
double read_as(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return static_cast<double>(v);
}

// An integer field's value by its SIZE (1, 2, 4 or 8 bytes).
template <class T1, class T2, class T4, class T8>
double integer_value(int size, const char* p) {
  switch (size) {
    case 1:
      return read_as<T1>(p);
    case 2:
      return read_as<T2>(p);
    case 4:
      return read_as<T4>(p);
    default:
      return read_as<T8>(p);
  }
}

// One value of field f, as a double, from its bytes.
double value(const Field& f, const char* p) {
  if (f.type == 'F') return f.size == 4 ? read_as<float>(p) : read_as<double>(p);
  if (f.type == 'U')
    return integer_value<std::uint8_t, std::uint16_t, std::uint32_t, std::uint64_t>(f.size, p);
  return integer_value<std::int8_t, std::int16_t, std::int32_t, std::int64_t>(f.size, p);
}

// The packed colour of an rgb/rgba field's 4 bytes: 0x00RRGGBB (PCL's PointXYZRGB).
void unpack(const char* p, std::uint8_t* rgb) {
  std::uint32_t v;
  std::memcpy(&v, p, sizeof v);
  rgb[0] = static_cast<std::uint8_t>((v >> 16) & 0xff);
  rgb[1] = static_cast<std::uint8_t>((v >> 8) & 0xff);
  rgb[2] = static_cast<std::uint8_t>(v & 0xff);
}

}  // namespace

CloudFile read_pcd_cloud(const std::string& path) {
  NERP_CHECK(std::filesystem::is_regular_file(path), path + ": no such file");
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  NERP_CHECK(in.good() || in.eof(), path + ": cannot be read");
  return parse_pcd_cloud(bytes, path);
}

CloudFile parse_pcd_cloud(const std::string& bytes, const std::string& path) {
  const Header h = read_header(path, bytes);
  const Field* xyz[3] = {find(h, "x"), find(h, "y"), find(h, "z")};
  for (const Field* f : xyz)
    NERP_CHECK(f != nullptr && f->type == 'F' && (f->size == 4 || f->size == 8) && f->count == 1,
               path + ": the points need fields x, y and z of TYPE F, SIZE 4 or 8, COUNT 1");
  const Field* colour = find(h, "rgb");
  if (colour == nullptr) colour = find(h, "rgba");
  if (colour != nullptr && (colour->size != 4 || colour->count != 1)) colour = nullptr;

  const auto n = static_cast<Index>(h.points);
  const std::size_t left = bytes.size() - h.body;
  // Every size is checked against the file before anything is allocated for it.
  const std::size_t total = h.record * static_cast<std::size_t>(n);  // binary bytes
  std::uint32_t packed = 0, unpacked = 0;
  if (h.data == "ascii") {
    NERP_CHECK(static_cast<std::size_t>(n) * h.values <= left,
               path + ": the data ends before its " + std::to_string(n) + " points");
  } else if (h.data == "binary") {
    NERP_CHECK(left >= total, path + ": the data holds " + std::to_string(left) + " bytes, " +
                                  std::to_string(n) + " points of " + std::to_string(h.record) +
                                  " bytes need " + std::to_string(total));
  } else {
    NERP_CHECK(left >= 8, path + ": binary_compressed data without its sizes");
    std::memcpy(&packed, bytes.data() + h.body, 4);
    std::memcpy(&unpacked, bytes.data() + h.body + 4, 4);
    // LZF expands a byte to at most ~100 (a 3-byte back-reference copies up to 264).
    NERP_CHECK(unpacked == total && left - 8 >= packed && total <= 128 * std::size_t{packed} + 8,
               path + ": binary_compressed sizes (" + std::to_string(packed) + " packed, " +
                   std::to_string(unpacked) + " unpacked) do not fit " + std::to_string(n) +
                   " points of " + std::to_string(h.record) + " bytes in " + std::to_string(left) +
                   " bytes of data");
  }
  CloudFile c;
  c.points.resize(n, 3);
  c.rgb.setConstant(n, 3, 128);
  c.has_colour = colour != nullptr;
  if (h.data == "ascii") {
    std::istringstream s(bytes.substr(h.body));
    std::vector<std::string> row(h.values);
    for (Index i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < h.values; ++k)
        NERP_CHECK(
            static_cast<bool>(s >> row[k]),
            path + ": the data ends at point " + std::to_string(i) + " of " + std::to_string(n));
      for (int a = 0; a < 3; ++a) {
        const std::string& t = row[xyz[a]->offset];
        char* end = nullptr;
        const double v = std::strtod(t.c_str(), &end);
        NERP_CHECK(end != t.c_str() && *end == '\0', path + ": point " + std::to_string(i) +
                                                         ": field " + xyz[a]->name + " '" + t +
                                                         "' is not a number");
        c.points(i, a) = static_cast<float>(v);
      }
      if (colour != nullptr) {
        // ASCII rgb is the packed word written as a float (PCL) or as an integer (rgba).
        const std::string& t = row[colour->offset];
        char word[4];
        if (colour->type == 'F') {
          const float v = std::strtof(t.c_str(), nullptr);
          std::memcpy(word, &v, 4);
        } else {
          const auto v = static_cast<std::uint32_t>(std::strtoul(t.c_str(), nullptr, 10));
          std::memcpy(word, &v, 4);
        }
        unpack(word, &c.rgb(i, 0));
      }
    }
    return c;
  }
  // Binary: one record per point. Compressed: LZF of the fields one after another (all points'
  // x, then all y, ...), behind the compressed and uncompressed sizes.
  std::string raw;
  const char* data = bytes.data() + h.body;
  if (h.data == "binary_compressed") {
    raw.resize(total);
    const unsigned got =
        total == 0 ? 0 : lzf_decompress(data + 8, packed, raw.data(), static_cast<unsigned>(total));
    NERP_CHECK(got == total, path + ": binary_compressed data does not decompress (LZF)");
    data = raw.data();
  }
  const bool by_field = h.data == "binary_compressed";
  const auto at = [&](const Field& f, Index i) {
    return by_field ? data + f.offset * static_cast<std::size_t>(n) +
                          static_cast<std::size_t>(i) * static_cast<std::size_t>(f.size)
                    : data + static_cast<std::size_t>(i) * h.record + f.offset;
  };
  for (Index i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) c.points(i, a) = static_cast<float>(value(*xyz[a], at(*xyz[a], i)));
    if (colour != nullptr) unpack(at(*colour, i), &c.rgb(i, 0));
  }
  return c;
}

}  // namespace nerp::graph
