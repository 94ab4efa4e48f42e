#pragma once
// The one PNG writer (and reader) of the project (pictures, plots, charts): encoded in memory and
// written atomically (core/atomic_file.h), so that a reader never sees half a picture. The pixels
// come as bytes, so that no OpenCV type reaches a header (docs/design.md §3); OpenCV stays inside
// core/png.cpp.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace nerp {

// pixels: rows x cols pixels of `channels` bytes each (1 grey, 3 BGR, 4 BGRA), row r starting
// at pixels + r * row_stride (row_stride >= cols * channels; e.g. a cv::Mat's data and step).
// requires: rows, cols >= 1.
// throws:   nerp::Error "<path>: cannot encode PNG..." or atomic_write's "<path>: ..." errors.
void write_png(const std::string& path, const std::uint8_t* pixels, int rows, int cols,
               int channels, std::size_t row_stride);

// A 16-bit single-channel PNG (depth images: value x depth_scale metres), rows packed.
// requires: rows, cols >= 1. throws: as write_png.
void write_png16(const std::string& path, const std::uint16_t* samples, int rows, int cols);

// A decoded PNG: rows x cols pixels of `channels` samples, 8 or 16 bits each, rows packed.
struct PngImage {
  int rows = 0, cols = 0, channels = 0, bits = 0;  // bits: 8 or 16
  std::vector<std::uint8_t> bytes8;                // bits == 8: rows * cols * channels
  std::vector<std::uint16_t> samples16;            // bits == 16: rows * cols * channels
};

// Reads a PNG as stored (no conversion of depth or channel count; colour comes as BGR, OpenCV's
// order, which the caller swaps).
// throws: nerp::Error "<path>: no such file", "<path>: not a readable PNG image", or
//         "<path>: <bits>-bit samples, expected 8 or 16".
PngImage read_png(const std::string& path);
// The same from a PNG file's bytes in memory (an upload); `what` names them in errors.
PngImage decode_png(const std::string& bytes, const std::string& what);

}  // namespace nerp
