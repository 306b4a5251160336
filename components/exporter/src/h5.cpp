#include "h5.hpp"

namespace sa::exporter::h5 {
namespace {

Id string_type() {
  Id t(H5Tcopy(H5T_C_S1), H5Tclose, "H5Tcopy");
  check(H5Tset_size(t.get(), H5T_VARIABLE), "H5Tset_size");
  check(H5Tset_cset(t.get(), H5T_CSET_UTF8), "H5Tset_cset");
  return t;
}

Id dataset_props(size_t rows, size_t cols, int deflate) {
  Id p(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "H5Pcreate");
  if (deflate > 0 && rows > 0) {
    hsize_t chunk[2] = {rows < 4096 ? rows : 4096, cols};
    check(H5Pset_chunk(p.get(), cols > 0 ? 2 : 1, chunk), "H5Pset_chunk");
    check(H5Pset_deflate(p.get(), static_cast<unsigned>(deflate)), "H5Pset_deflate");
  }
  return p;
}

Id write_numeric(hid_t parent, const std::string& name, hid_t file_type, hid_t mem_type, const void* data,
                 size_t rows, size_t cols, int deflate) {
  hsize_t dims[2] = {rows, cols};
  Id space(H5Screate_simple(cols > 0 ? 2 : 1, dims, nullptr), H5Sclose, "H5Screate_simple(" + name + ")");
  Id props = dataset_props(rows, cols, deflate);
  Id ds(H5Dcreate2(parent, name.c_str(), file_type, space.get(), H5P_DEFAULT, props.get(), H5P_DEFAULT), H5Dclose,
        "H5Dcreate2(" + name + ")");
  if (rows > 0) check(H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "H5Dwrite(" + name + ")");
  return ds;
}

}  // namespace

Id create_file(const std::string& path) {
  // No exit-time library cleanup: it would flush a file that a failed export left open
  // (its temporary file already removed) and crashed doing so after a write error (EFBIG).
  // Every file kept is closed explicitly (Id::close). Must precede the first HDF5 call.
  static const herr_t no_atexit = H5dont_atexit();
  (void)no_atexit;
  // Track link creation order so that h5py lists episode_10 after episode_9.
  Id fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose, "H5Pcreate");
  check(H5Pset_link_creation_order(fcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
        "H5Pset_link_creation_order");
  return Id(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.get(), H5P_DEFAULT), H5Fclose, "create " + path);
}

Id create_group(hid_t parent, const std::string& name) {
  Id gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose, "H5Pcreate");
  check(H5Pset_link_creation_order(gcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
        "H5Pset_link_creation_order");
  return Id(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose, "create group " + name);
}

void attr_string(hid_t obj, const std::string& name, const std::string& value) {
  Id t = string_type();
  Id space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
  Id a(H5Acreate2(obj, name.c_str(), t.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
       "attribute " + name);
  const char* p = value.c_str();
  check(H5Awrite(a.get(), t.get(), &p), "write attribute " + name);
}

void attr_int(hid_t obj, const std::string& name, int64_t value) {
  Id space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
  Id a(H5Acreate2(obj, name.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
       "attribute " + name);
  check(H5Awrite(a.get(), H5T_NATIVE_INT64, &value), "write attribute " + name);
}

void attr_double(hid_t obj, const std::string& name, double value) {
  Id space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
  Id a(H5Acreate2(obj, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
       "attribute " + name);
  check(H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &value), "write attribute " + name);
}

Id write_f64(hid_t parent, const std::string& name, const std::vector<double>& data, size_t rows, size_t cols,
             int deflate) {
  return write_numeric(parent, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data.data(), rows, cols, deflate);
}

Id write_i64(hid_t parent, const std::string& name, const std::vector<int64_t>& data, int deflate) {
  return write_numeric(parent, name, H5T_STD_I64LE, H5T_NATIVE_INT64, data.data(), data.size(), 0, deflate);
}

Id write_i32(hid_t parent, const std::string& name, const std::vector<int32_t>& data, int deflate) {
  return write_numeric(parent, name, H5T_STD_I32LE, H5T_NATIVE_INT32, data.data(), data.size(), 0, deflate);
}

Id write_vlen_u8(hid_t parent, const std::string& name, const std::vector<std::vector<uint8_t>>& rows) {
  Id t(H5Tvlen_create(H5T_NATIVE_UINT8), H5Tclose, "H5Tvlen_create");
  hsize_t dims[1] = {rows.size()};
  Id space(H5Screate_simple(1, dims, nullptr), H5Sclose, "H5Screate_simple(" + name + ")");
  Id ds(H5Dcreate2(parent, name.c_str(), t.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose,
        "H5Dcreate2(" + name + ")");
  std::vector<hvl_t> v(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    v[i].len = rows[i].size();
    v[i].p = const_cast<uint8_t*>(rows[i].data());
  }
  if (!rows.empty()) check(H5Dwrite(ds.get(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "H5Dwrite(" + name + ")");
  return ds;
}

Id write_strings(hid_t parent, const std::string& name, const std::vector<std::string>& rows) {
  Id t = string_type();
  hsize_t dims[1] = {rows.size()};
  Id space(H5Screate_simple(1, dims, nullptr), H5Sclose, "H5Screate_simple(" + name + ")");
  Id ds(H5Dcreate2(parent, name.c_str(), t.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose,
        "H5Dcreate2(" + name + ")");
  std::vector<const char*> p(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) p[i] = rows[i].c_str();
  if (!rows.empty()) check(H5Dwrite(ds.get(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), "H5Dwrite(" + name + ")");
  return ds;
}

}  // namespace sa::exporter::h5
