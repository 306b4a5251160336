# GoogleTest may not be found at the top level yet; find it here if needed.
if(NOT TARGET GTest::gtest)
  find_package(GTest REQUIRED)
endif()
pkg_check_modules(MCAP_TEST_ZLIB REQUIRED IMPORTED_TARGET zlib)
pkg_check_modules(MCAP_TEST_ZSTD REQUIRED IMPORTED_TARGET libzstd)

sa_add_test(NAME mcap_writer_test SOURCES writer_test.cpp DEPS sa::mcap PkgConfig::MCAP_TEST_ZLIB LABELS unit TIMEOUT 60)
sa_add_test(NAME mcap_reader_test SOURCES reader_test.cpp DEPS sa::mcap LABELS unit TIMEOUT 60)
sa_add_test(NAME mcap_recover_test SOURCES recover_test.cpp DEPS sa::mcap LABELS unit TIMEOUT 120)
# Independent reader (Node.js, @mcap/core); installs npm packages into the build tree on first run.
sa_add_test(NAME mcap_node_validate_test SOURCES node_validate_test.cpp DEPS sa::mcap LABELS integration TIMEOUT 300)

# Write-throughput measurement, run by hand (not a test).
add_executable(mcap_write_bench write_bench.cpp)
target_link_libraries(mcap_write_bench PRIVATE sa::mcap sa::warnings)
