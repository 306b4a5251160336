cmake_minimum_required(VERSION 3.25)
project(SharedAssembly VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(SA_WERROR "Treat warnings as errors (on in CI)" OFF)
option(SA_BUILD_TESTS "Build the test suite" ON)
# A second build folder with sanitizers (./sa test runs the unit and DDS tests there in CI):
# "address,undefined" or "thread". Any finding aborts the program, so a test fails on it.
set(SA_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined | thread | empty")
# libFuzzer targets (tests/fuzz, `./sa fuzz`): clang only, together with SA_SANITIZE.
option(SA_FUZZ "Build the libFuzzer targets in tests/fuzz (clang)" OFF)
if(SA_SANITIZE)
  if(SA_SANITIZE MATCHES "thread" AND SA_SANITIZE MATCHES "address")
    message(FATAL_ERROR "SA_SANITIZE=${SA_SANITIZE}: ThreadSanitizer cannot be combined with AddressSanitizer")
  endif()
  add_compile_options(-fsanitize=${SA_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${SA_SANITIZE})
endif()
if(SA_FUZZ AND (NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT SA_SANITIZE MATCHES "address"))
  message(FATAL_ERROR "SA_FUZZ needs clang's libFuzzer and SA_SANITIZE=address,undefined: "
                      "-DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DSA_SANITIZE=address,undefined")
endif()

# Project-wide warning set, applied per target so that generated C code is not affected.
add_library(sa_warnings INTERFACE)
target_compile_options(sa_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor>
  $<$<AND:$<COMPILE_LANGUAGE:CXX>,$<BOOL:${SA_WERROR}>>:-Werror>)
add_library(sa::warnings ALIAS sa_warnings)

find_package(CycloneDDS REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(Threads REQUIRED)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SaHelpers)

add_subdirectory(idl)
add_subdirectory(components)
add_subdirectory(sim)
add_subdirectory(tools)
if(SA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
