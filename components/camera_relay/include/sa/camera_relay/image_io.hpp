#pragma once
// Image files: JPEG (libjpeg-turbo) and PNG (libpng) to RGB8, chosen by the file's magic
// bytes (not its extension); RGB8 to binary PPM and PNG. Reading never throws: a file
// that cannot be read or decoded returns false with a message, so that a frame source can
// skip it and count it.
#include <cstdint>
#include <string>
#include <vector>

#include "sa/camera_relay/image.hpp"
#include "sa/camera_relay/jpeg.hpp"

namespace sa::camera_relay {

enum class ImageFileType { unknown, jpeg, png };
ImageFileType detect_image_type(const uint8_t* data, size_t size) noexcept;

// Reads the whole file into `bytes` (reusing its capacity). False with `error` set on failure.
bool read_file_bytes(const std::string& path, std::vector<uint8_t>& bytes, std::string& error) noexcept;

// Decodes JPEG or PNG bytes to RGB8 (PNG: any bit depth / palette / alpha, converted; alpha
// dropped against black). False with `error` set for unknown or corrupt data.
bool decode_image(const uint8_t* data, size_t size, JpegDecoder& jpeg, RgbImage& out, std::string& error) noexcept;

// Writes binary PPM (P6) / PNG. Throw RuntimeError naming the path on failure.
void write_ppm(const std::string& path, const RgbImage& image);
void write_png(const std::string& path, const RgbImage& image);
// Writes raw bytes (e.g. a JPEG frame). Throws RuntimeError naming the path on failure.
void write_bytes(const std::string& path, const uint8_t* data, size_t size);

}  // namespace sa::camera_relay
