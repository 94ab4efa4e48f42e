#include "core/png.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"

namespace nerp {

void write_png(const std::string& path, const std::uint8_t* pixels, int rows, int cols,
               int channels, std::size_t row_stride) {
  NERP_CHECK(rows >= 1 && cols >= 1 && (channels == 1 || channels == 3 || channels == 4) &&
                 row_stride >= static_cast<std::size_t>(cols) * static_cast<std::size_t>(channels),
             path + ": cannot encode PNG: " + std::to_string(rows) + " x " + std::to_string(cols) +
                 " x " + std::to_string(channels) + " pixels, row stride " +
                 std::to_string(row_stride));
  // A header over the caller's bytes (no copy); imencode only reads them.
  const cv::Mat img(rows, cols, CV_8UC(channels), const_cast<std::uint8_t*>(pixels), row_stride);
  std::vector<unsigned char> png;
  try {
    NERP_CHECK(cv::imencode(".png", img, png), path + ": cannot encode PNG");
  } catch (const cv::Exception& e) {
    throw Error(path + ": cannot encode PNG: " + e.what());
  }
  atomic_write(path, png.data(), png.size());
}

}  // namespace nerp
