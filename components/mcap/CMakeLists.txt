# MCAP writer/reader/recovery for the logger (own implementation; Debian ships no MCAP C++ library).
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)

sa_add_library(NAME mcap
  SOURCES src/wire.cpp src/compression.cpp src/file.cpp src/writer.cpp src/reader.cpp src/recover.cpp
  PUBLIC_DEPS sa::common
  PRIVATE_DEPS PkgConfig::ZSTD PkgConfig::LZ4 PkgConfig::ZLIB Threads::Threads)
