#pragma once
// The one PNG writer of the project (pictures, plots, charts): encoded in memory and written
// atomically (core/atomic_file.h), so that a reader never sees half a picture. The pixels come
// as bytes, so that no OpenCV type reaches a header (docs/design.md §3); OpenCV stays inside
// core/png.cpp.
#include <cstddef>
#include <cstdint>
#include <string>

namespace nerp {

// pixels: rows x cols pixels of `channels` bytes each (1 grey, 3 BGR, 4 BGRA), row r starting
// at pixels + r * row_stride (row_stride >= cols * channels; e.g. a cv::Mat's data and step).
// requires: rows, cols >= 1.
// throws:   nerp::Error "<path>: cannot encode PNG..." or atomic_write's "<path>: ..." errors.
void write_png(const std::string& path, const std::uint8_t* pixels, int rows, int cols,
               int channels, std::size_t row_stride);

}  // namespace nerp
