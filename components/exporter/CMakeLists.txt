# sa::exporter: recordings (MCAP) -> training-ready episodes (HDF5, docs/dataset_format.md).
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)

sa_add_library(NAME exporter
  SOURCES src/export_hdf5.cpp src/h5.cpp
  PUBLIC_DEPS sa::common
  PRIVATE_DEPS sa::logger sa::logger_node sa::mcap sa::dds sa::idl PkgConfig::HDF5)
