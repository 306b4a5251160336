#include "sa/camera_relay/image_io.hpp"

#include <png.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <new>

#include "sa/common/error.hpp"

namespace sa::camera_relay {

ImageFileType detect_image_type(const uint8_t* data, size_t size) noexcept {
  if (size >= 3 && data[0] == 0xFF && data[1] == 0xD8 && data[2] == 0xFF) return ImageFileType::jpeg;
  static constexpr uint8_t kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (size >= 8 && std::memcmp(data, kPng, 8) == 0) return ImageFileType::png;
  return ImageFileType::unknown;
}

bool read_file_bytes(const std::string& path, std::vector<uint8_t>& bytes, std::string& error) noexcept {
  try {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (f == nullptr) {
      error = "cannot open '" + path + "': " + std::strerror(errno);
      return false;
    }
    bytes.clear();
    uint8_t chunk[65536];
    for (;;) {
      const size_t n = std::fread(chunk, 1, sizeof(chunk), f);
      bytes.insert(bytes.end(), chunk, chunk + n);
      if (n < sizeof(chunk)) break;
    }
    const bool failed = std::ferror(f) != 0;
    std::fclose(f);
    if (failed) {
      error = "cannot read '" + path + "'";
      return false;
    }
    return true;
  } catch (const std::bad_alloc&) {
    error = "out of memory reading '" + path + "'";
    return false;
  }
}

namespace {

bool decode_png(const uint8_t* data, size_t size, RgbImage& out, std::string& error) {
  png_image img;
  std::memset(&img, 0, sizeof(img));
  img.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_memory(&img, data, size) == 0) {
    error = std::string("not a readable PNG: ") + img.message;
    png_image_free(&img);
    return false;
  }
  if (img.width == 0 || img.height == 0 || img.width > 16384 || img.height > 16384) {
    error = "PNG size " + std::to_string(img.width) + "x" + std::to_string(img.height) + " out of range";
    png_image_free(&img);
    return false;
  }
  img.format = PNG_FORMAT_RGB;
  out.resize(static_cast<int>(img.width), static_cast<int>(img.height));
  const png_color black{0, 0, 0};
  if (png_image_finish_read(&img, &black, out.pixels.data(), 0, nullptr) == 0) {
    error = std::string("corrupt PNG data: ") + img.message;
    png_image_free(&img);
    return false;
  }
  return true;
}

}  // namespace

bool decode_image(const uint8_t* data, size_t size, JpegDecoder& jpeg, RgbImage& out, std::string& error) noexcept {
  try {
    switch (detect_image_type(data, size)) {
      case ImageFileType::jpeg:
        if (!jpeg.decode_rgb(data, size, out)) {
          error = jpeg.error();
          return false;
        }
        return true;
      case ImageFileType::png: return decode_png(data, size, out, error);
      case ImageFileType::unknown: break;
    }
    error = "neither JPEG nor PNG data";
    return false;
  } catch (const std::bad_alloc&) {
    error = "out of memory";
    return false;
  }
}

void write_bytes(const std::string& path, const uint8_t* data, size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) throw RuntimeError("cannot write '" + path + "': " + std::strerror(errno));
  const size_t n = std::fwrite(data, 1, size, f);
  const bool ok = n == size && std::fclose(f) == 0;
  if (!ok) throw RuntimeError("cannot write '" + path + "': " + std::strerror(errno));
}

void write_ppm(const std::string& path, const RgbImage& image) {
  const std::string header = "P6\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n255\n";
  std::vector<uint8_t> bytes(header.begin(), header.end());
  bytes.insert(bytes.end(), image.pixels.begin(), image.pixels.end());
  write_bytes(path, bytes.data(), bytes.size());
}

void write_png(const std::string& path, const RgbImage& image) {
  png_image img;
  std::memset(&img, 0, sizeof(img));
  img.version = PNG_IMAGE_VERSION;
  img.width = static_cast<png_uint_32>(image.width);
  img.height = static_cast<png_uint_32>(image.height);
  img.format = PNG_FORMAT_RGB;
  if (png_image_write_to_file(&img, path.c_str(), 0, image.pixels.data(), 0, nullptr) == 0) {
    const std::string why = img.message;
    png_image_free(&img);
    throw RuntimeError("cannot write '" + path + "': " + why);
  }
}

}  // namespace sa::camera_relay
