// safetensors: round trips, the exact bytes of the format, and every kind of bad file.
#include "core/safetensors.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "support/test_util.h"

namespace nerp::safetensors {
namespace {

using test::ScratchDir;

// A file built by hand from the format spec: u64 little-endian header length, JSON, data.
std::string raw_file(const std::string& header, const std::string& data, std::uint64_t len) {
  std::string out(8, '\0');
  for (int i = 0; i < 8; ++i) out[i] = static_cast<char>((len >> (8 * i)) & 0xff);
  return out + header + data;
}
std::string raw_file(const std::string& header, const std::string& data) {
  return raw_file(header, data, header.size());
}

TEST(Safetensors, RoundTripAllDTypesWithMetadata) {
  ScratchDir dir;
  MatT<float> f32(3, 4);
  for (int i = 0; i < 12; ++i) f32.data()[i] = 0.25f * static_cast<float>(i) - 1.1f;
  MatT<double> f64(2, 2);
  f64 << 1.0 / 3.0, -2.5e-300, 1e300, 0.0;
  MatT<float> f16(1, 5);
  f16 << 1.0f, -0.5f, 65504.0f, 0.1f, std::ldexp(1.0f, -24);
  MatT<double> i64(1, 3);
  i64 << 0.0, -5.0, std::ldexp(1.0, 40);
  MatT<float> bias(1, 3);
  bias << 1, 2, 3;

  File f;
  f.metadata = {{"format", "pt"}, {"step", "100"}};
  f.tensors["enc.w"] = from_matrix(f32);
  f.tensors["enc.b"] = from_matrix(bias, {3});
  f.tensors["x64"] = from_matrix(f64, {}, DType::F64);
  f.tensors["half"] = from_matrix(f16, {5}, DType::F16);
  f.tensors["count"] = from_matrix(i64, {3}, DType::I64);
  f.tensors["idx"] = from_matrix(bias, {3}, DType::I32);
  f.tensors["mask"] = from_matrix(bias, {1, 3}, DType::U8);
  f.tensors["empty"] = from_matrix(MatT<float>(0, 4));
  write(dir.file("m.safetensors"), f);

  const File g = read(dir.file("m.safetensors"));
  EXPECT_EQ(g.metadata, f.metadata);
  ASSERT_EQ(g.tensors.size(), f.tensors.size());
  for (const auto& [name, t] : f.tensors) {
    const Tensor& u = g.tensors.at(name);
    EXPECT_EQ(u.dtype, t.dtype) << name;
    EXPECT_EQ(u.shape, t.shape) << name;
    EXPECT_EQ(u.data, t.data) << name;
  }
  EXPECT_EQ(g.tensors.at("enc.b").shape, (std::vector<std::int64_t>{3}));
  EXPECT_EQ(to_matrix<float>(g.tensors.at("enc.w"), 3, 4, "enc.w"), f32);
  EXPECT_EQ(to_matrix<float>(g.tensors.at("enc.b"), 1, 3, "enc.b"), bias);
  EXPECT_EQ(to_matrix<double>(g.tensors.at("x64"), 2, 2, "x64"), f64);
  // 0.1 is not a half: it comes back as the nearest one, 0x2e66.
  EXPECT_EQ(to_matrix<float>(g.tensors.at("half"), 1, 5, "half")(3), 0.0999755859375f);
  const MatT<float> h = to_matrix<float>(g.tensors.at("half"), 1, 5, "half");
  for (int i : {0, 1, 2, 4}) EXPECT_EQ(h(i), f16(i)) << i;  // exactly representable
  EXPECT_EQ(to_matrix<double>(g.tensors.at("count"), 1, 3, "count"), i64);
  EXPECT_EQ(to_matrix<float>(g.tensors.at("idx"), 3, 1, "idx").transpose(), bias);
  EXPECT_EQ(to_matrix<float>(g.tensors.at("mask"), 1, 3, "mask"), bias);
  EXPECT_EQ(to_matrix<float>(g.tensors.at("empty"), 0, 4, "empty").size(), 0);
  // F32 data really is float32 little-endian: check one element by hand.
  float first;
  std::memcpy(&first, g.tensors.at("enc.w").data.data(), 4);
  EXPECT_EQ(first, -1.1f);
}

TEST(Safetensors, WriteProducesTheExactBytesOfTheFormat) {
  ScratchDir dir;
  MatT<float> m(1, 2);
  m << 1.0f, -2.0f;
  File f;
  f.tensors["w"] = from_matrix(m, {2});
  write(dir.file("w.safetensors"), f);

  // Compact JSON with sorted keys, padded with spaces so the data starts on an 8-byte boundary.
  std::string header = R"({"w":{"data_offsets":[0,8],"dtype":"F32","shape":[2]}})";
  header.append((8 - header.size() % 8) % 8, ' ');
  ASSERT_EQ(header.size() % 8, 0u);
  const std::string data("\x00\x00\x80\x3f\x00\x00\x00\xc0", 8);  // 1.0f, -2.0f little-endian
  EXPECT_EQ(read_file(dir.file("w.safetensors")), raw_file(header, data));
}

TEST(Safetensors, ReadsFilesWrittenInPythonKeyOrder) {
  ScratchDir dir;
  // What safetensors.torch.save_file writes: metadata first, dtype/shape/data_offsets order.
  const std::string header =
      R"({"__metadata__":{"format":"pt"},"b":{"dtype":"F32","shape":[1],"data_offsets":[8,12]},)"
      R"("a":{"dtype":"F64","shape":[],"data_offsets":[0,8]}}    )";
  std::string data(12, '\0');
  const double a = 2.5;
  const float b = -1.0f;
  std::memcpy(data.data(), &a, 8);
  std::memcpy(data.data() + 8, &b, 4);
  atomic_write(dir.file("py.safetensors"), raw_file(header, data));
  const File f = read(dir.file("py.safetensors"));
  EXPECT_EQ(f.metadata.at("format"), "pt");
  EXPECT_EQ(f.tensors.at("a").shape.size(), 0u);  // a 0-d scalar
  EXPECT_EQ(to_matrix<double>(f.tensors.at("a"), 1, 1, "a")(0), 2.5);
  EXPECT_EQ(to_matrix<float>(f.tensors.at("b"), 1, 1, "b")(0), -1.0f);
}

// Every bad file names the path and says what is wrong.
class BadFile : public ::testing::Test {
 protected:
  std::string write_raw(const std::string& bytes) {
    const std::string path = dir_.file("bad.safetensors");
    atomic_write(path, bytes);
    return path;
  }
  ScratchDir dir_;
};

TEST_F(BadFile, Truncated) {
  const std::string p = write_raw("abc");
  EXPECT_ERROR_HAS(read(p), p.c_str(), "truncated");
}

TEST_F(BadFile, HeaderLengthLargerThanFile) {
  const std::string p = write_raw(raw_file("{}", "", 1000));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "header length 1000");
  const std::string q = write_raw(raw_file("{}", "", ~std::uint64_t{0}));  // no overflow
  EXPECT_ERROR_HAS(read(q), q.c_str(), "header length");
}

TEST_F(BadFile, InvalidJson) {
  std::string p = write_raw(raw_file("{\"a\": [1, 2", ""));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "JSON");
  p = write_raw(raw_file("[1, 2]", ""));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "JSON", "object");
}

TEST_F(BadFile, UnknownDType) {
  const std::string p =
      write_raw(raw_file(R"({"w":{"dtype":"Q4","shape":[2],"data_offsets":[0,1]}})", "x"));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "'w'", "dtype 'Q4'");
}

TEST_F(BadFile, BadShapes) {
  std::string p = write_raw(raw_file(R"({"w":{"dtype":"F32","shape":[-1,2],"data_offsets":[0,8]}})",
                                     std::string(8, '\0')));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "'w'", "shape [-1, 2]");
  p = write_raw(raw_file(R"({"w":{"dtype":"F32","shape":[2.5],"data_offsets":[0,8]}})",
                         std::string(8, '\0')));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "'w'", "shape");
  // The sizes disagree: [2, 3] of F32 is 24 bytes, the offsets give 12.
  p = write_raw(raw_file(R"({"w":{"dtype":"F32","shape":[2,3],"data_offsets":[0,12]}})",
                         std::string(12, '\0')));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "'w'", "data_offsets [0, 12] do not match shape [2, 3]",
                   "24 bytes");
  // A shape whose element count overflows must not wrap around to a small size.
  p = write_raw(raw_file(
      R"({"w":{"dtype":"F32","shape":[4294967296,4294967296],"data_offsets":[0,0]}})", ""));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "'w'", "shape");
}

TEST_F(BadFile, OffsetsOutOfRangeOverlappingOrWithGaps) {
  const std::string d12(12, '\0');
  std::string p = write_raw(
      raw_file(R"({"w":{"dtype":"F32","shape":[4],"data_offsets":[0,16]}})", std::string(8, '\0')));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "'w'", "data_offsets [0, 16]", "out of range");
  p = write_raw(raw_file(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[8,4]}})", d12));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "data_offsets [8, 4]");
  p = write_raw(raw_file(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[-4,0]}})", d12));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "data_offsets");
  p = write_raw(raw_file(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                         R"("b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})",
                         d12));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "'b'", "overlap", "'a'");
  p = write_raw(raw_file(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                         R"("b":{"dtype":"F32","shape":[1],"data_offsets":[8,12]}})",
                         d12));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "'b'", "gap");
  p = write_raw(raw_file(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", d12));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "data_offsets cover 8 of the 12", "trailing");
  p = write_raw(raw_file(R"({"a":{"dtype":"F32","shape":[2]}})", d12));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "'a'", "data_offsets");
}

TEST_F(BadFile, MetadataValuesMustBeStrings) {
  std::string p = write_raw(raw_file(R"({"__metadata__":{"step":3}})", ""));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "__metadata__", "'step'", "not a string");
  p = write_raw(raw_file(R"({"__metadata__":[1]})", ""));
  EXPECT_ERROR_HAS(read(p), p.c_str(), "__metadata__");
}

TEST_F(BadFile, MissingFile) {
  const std::string p = dir_.file("nope.safetensors");
  EXPECT_ERROR_HAS(read(p), p.c_str(), "cannot open");
}

TEST(Safetensors, ToMatrixChecksTheElementCountAndNamesBothShapes) {
  const MatT<float> zeros = MatT<float>::Zero(2, 3);
  const Tensor t = from_matrix(zeros);
  EXPECT_THROW(to_matrix<float>(t, 3, 3, "enc.w"), ShapeError);
  EXPECT_ERROR_HAS(to_matrix<float>(t, 3, 3, "enc.w"), "'enc.w'", "[2, 3]", "(3, 3)");
  // Same element count, other shape: allowed (e.g. a bias stored as [n] loads as (1, n)).
  EXPECT_EQ(to_matrix<float>(t, 3, 2, "enc.w").rows(), 3);
}

TEST(Safetensors, FromMatrixChecksShapeAndIntegerValues) {
  const MatT<double> m = MatT<double>::Constant(2, 2, 1.5);
  EXPECT_ERROR_HAS(from_matrix(m, {3}), "[3]", "(2, 2)");
  EXPECT_ERROR_HAS(from_matrix(m, {}, DType::I64), "I64");
  const MatT<double> big = MatT<double>::Constant(1, 1, 256.0);
  const MatT<double> negative = MatT<double>::Constant(1, 1, -1.0);
  EXPECT_ERROR_HAS(from_matrix(big, {}, DType::U8), "U8");
  EXPECT_ERROR_HAS(from_matrix(negative, {}, DType::U8), "U8");
}

TEST(Safetensors, WriteRejectsInconsistentTensorsAndLeavesNoFile) {
  ScratchDir dir;
  File f;
  Tensor t;
  t.shape = {2, 2};
  t.data.resize(15);  // 2x2 F32 needs 16
  f.tensors["w"] = t;
  const std::string p = dir.file("x.safetensors");
  EXPECT_ERROR_HAS(write(p, f), p.c_str(), "'w'", "15 data bytes");
  EXPECT_FALSE(std::filesystem::exists(p));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(Safetensors, DTypeNamesAndSizes) {
  EXPECT_STREQ(dtype_name(DType::F16), "F16");
  EXPECT_STREQ(dtype_name(DType::I64), "I64");
  EXPECT_EQ(dtype_size(DType::F16), 2u);
  EXPECT_EQ(dtype_size(DType::F64), 8u);
  EXPECT_EQ(dtype_size(DType::U8), 1u);
}

}  // namespace
}  // namespace nerp::safetensors
