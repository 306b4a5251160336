#pragma once
// Minimal RAII over the HDF5 C API for the exporter: every failed call throws with the
// object and operation named.
#include <hdf5.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sa/common/error.hpp"

namespace sa::exporter::h5 {

class Id {
 public:
  using Closer = herr_t (*)(hid_t);
  Id() = default;
  Id(hid_t id, Closer c, const std::string& what) : id_(id), close_(c) {
    if (id < 0) throw RuntimeError("HDF5: " + what + " failed");
  }
  ~Id() { reset(); }
  Id(Id&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Id& operator=(Id&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      close_ = o.close_;
      o.id_ = -1;
    }
    return *this;
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  void reset() {
    if (id_ >= 0 && close_ != nullptr) close_(id_);
    id_ = -1;
  }
  // Closes now and throws if that fails (closing a file flushes it: a full disk shows here).
  void close(const std::string& what) {
    const herr_t rc = id_ >= 0 && close_ != nullptr ? close_(id_) : 0;
    id_ = -1;
    if (rc < 0) throw RuntimeError("HDF5: closing " + what + " failed");
  }
  hid_t get() const { return id_; }

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

inline void check(herr_t rc, const std::string& what) {
  if (rc < 0) throw RuntimeError("HDF5: " + what + " failed");
}

Id create_file(const std::string& path);
Id create_group(hid_t parent, const std::string& name);

// Attributes.
void attr_string(hid_t obj, const std::string& name, const std::string& value);
void attr_int(hid_t obj, const std::string& name, int64_t value);
void attr_double(hid_t obj, const std::string& name, double value);

// Datasets [rows] or [rows, cols], row-major. `deflate` 0..9 (chunked when > 0 and rows > 0).
Id write_f64(hid_t parent, const std::string& name, const std::vector<double>& data, size_t rows, size_t cols,
             int deflate);
Id write_i64(hid_t parent, const std::string& name, const std::vector<int64_t>& data, int deflate);
Id write_i32(hid_t parent, const std::string& name, const std::vector<int32_t>& data, int deflate);
// One variable-length uint8 array per row (encoded image bytes).
Id write_vlen_u8(hid_t parent, const std::string& name, const std::vector<std::vector<uint8_t>>& rows);
// Variable-length UTF-8 strings.
Id write_strings(hid_t parent, const std::string& name, const std::vector<std::string>& rows);

}  // namespace sa::exporter::h5
