#include "core/png.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstring>
#include <filesystem>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"

namespace nerp {
namespace {

// Encodes in memory, then writes atomically: a reader never sees half a picture.
void encode_and_write(const std::string& path, const cv::Mat& img) {
  std::vector<unsigned char> png;
  try {
    NERP_CHECK(cv::imencode(".png", img, png), path + ": cannot encode PNG");
  } catch (const cv::Exception& e) {
    throw Error(path + ": cannot encode PNG: " + e.what());
  }
  atomic_write(path, png.data(), png.size());
}

}  // namespace

void write_png(const std::string& path, const std::uint8_t* pixels, int rows, int cols,
               int channels, std::size_t row_stride) {
  NERP_CHECK(rows >= 1 && cols >= 1 && (channels == 1 || channels == 3 || channels == 4) &&
                 row_stride >= static_cast<std::size_t>(cols) * static_cast<std::size_t>(channels),
             path + ": cannot encode PNG: " + std::to_string(rows) + " x " + std::to_string(cols) +
                 " x " + std::to_string(channels) + " pixels, row stride " +
                 std::to_string(row_stride));
  // A header over the caller's bytes (no copy); imencode only reads them.
  const cv::Mat img(rows, cols, CV_8UC(channels), const_cast<std::uint8_t*>(pixels), row_stride);
  encode_and_write(path, img);
}

PngImage read_png(const std::string& path) {
  NERP_CHECK(std::filesystem::is_regular_file(path), path + ": no such file");
  return decode_png(read_file(path), path);
}

PngImage decode_png(const std::string& bytes, const std::string& what) {
  cv::Mat img;
  try {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1,
                      const_cast<char*>(bytes.data()));
    if (!bytes.empty()) img = cv::imdecode(raw, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw Error(what + ": not a readable PNG image (" + e.what() + ")");
  }
  NERP_CHECK(!img.empty(), what + ": not a readable PNG image");
  PngImage out;
  out.rows = img.rows;
  out.cols = img.cols;
  out.channels = img.channels();
  const int depth = img.depth();
  NERP_CHECK(depth == CV_8U || depth == CV_16U,
             what + ": " + std::to_string(8 * static_cast<int>(img.elemSize1())) +
                 "-bit samples, expected 8 or 16");
  out.bits = depth == CV_8U ? 8 : 16;
  const std::size_t row =
      static_cast<std::size_t>(img.cols) * static_cast<std::size_t>(out.channels);
  if (out.bits == 8) {
    out.bytes8.resize(row * static_cast<std::size_t>(img.rows));
    for (int r = 0; r < img.rows; ++r)
      std::memcpy(out.bytes8.data() + row * static_cast<std::size_t>(r), img.ptr<std::uint8_t>(r),
                  row);
  } else {
    out.samples16.resize(row * static_cast<std::size_t>(img.rows));
    for (int r = 0; r < img.rows; ++r)
      std::memcpy(out.samples16.data() + row * static_cast<std::size_t>(r),
                  img.ptr<std::uint16_t>(r), row * sizeof(std::uint16_t));
  }
  return out;
}

void write_png16(const std::string& path, const std::uint16_t* samples, int rows, int cols) {
  NERP_CHECK(rows >= 1 && cols >= 1, path + ": cannot encode PNG: " + std::to_string(rows) + " x " +
                                         std::to_string(cols) + " samples");
  const cv::Mat img(rows, cols, CV_16UC1, const_cast<std::uint16_t*>(samples));
  encode_and_write(path, img);
}

}  // namespace nerp
