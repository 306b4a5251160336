# libFuzzer targets (SA_FUZZ=ON, clang, with SA_SANITIZE=address,undefined): `./sa fuzz` runs
# them for as long as asked; each is also a ctest test (label fuzz) that replays the crash
# inputs kept in <target>/regressions and fuzzes for SA_FUZZ_SECONDS (default 15).
# The project libraries a target links are compiled with coverage instrumentation
# (-fsanitize=fuzzer-no-link) so that libFuzzer sees into them; the rest of the build not.
set(SA_FUZZ_RUNNER ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh)
add_custom_target(fuzz)

function(sa_instrument_for_fuzzing)
  foreach(lib ${ARGN})
    get_target_property(real ${lib} ALIASED_TARGET)
    target_compile_options(${real} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
endfunction()

# sa_add_fuzzer(NAME <target> SOURCES ... DEPS ... SEEDS <dir>...)
function(sa_add_fuzzer)
  cmake_parse_arguments(A "" "NAME" "SOURCES;DEPS;SEEDS" ${ARGN})
  add_executable(${A_NAME}_fuzz ${A_SOURCES})
  target_link_libraries(${A_NAME}_fuzz PRIVATE ${A_DEPS})
  target_compile_options(${A_NAME}_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(${A_NAME}_fuzz PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${A_NAME}_fuzz PRIVATE SA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(fuzz ${A_NAME}_fuzz)
  sa_instrument_for_fuzzing(${A_DEPS})
  # The runner's arguments: binary, target name, regressions dir, work dir, seed dirs.
  set(seeds "")
  foreach(s ${A_SEEDS})
    list(APPEND seeds ${PROJECT_SOURCE_DIR}/${s})
  endforeach()
  add_test(NAME fuzz_${A_NAME}
    COMMAND ${SA_FUZZ_RUNNER} $<TARGET_FILE:${A_NAME}_fuzz> ${A_NAME} ${CMAKE_CURRENT_SOURCE_DIR}/${A_NAME}/regressions
            ${CMAKE_CURRENT_BINARY_DIR}/work/${A_NAME} ${seeds})
  set_tests_properties(fuzz_${A_NAME} PROPERTIES LABELS fuzz TIMEOUT 300)
  set_property(GLOBAL APPEND PROPERTY SA_FUZZ_TARGETS ${A_NAME})
endfunction()

sa_add_fuzzer(NAME mcap_reader SOURCES mcap_reader_fuzz.cpp DEPS sa::mcap SEEDS tests/fuzz/mcap/seeds)
sa_add_fuzzer(NAME mcap_recover SOURCES mcap_recover_fuzz.cpp DEPS sa::mcap SEEDS tests/fuzz/mcap/seeds)
sa_add_fuzzer(NAME cdr_decode SOURCES cdr_decode_fuzz.cpp DEPS sa::cdr sa::idl SEEDS tests/fuzz/cdr_decode/seeds)
sa_add_fuzzer(NAME idl_parser SOURCES idl_parser_fuzz.cpp DEPS sa::cdr SEEDS idl tests/fuzz/idl_parser/seeds)
sa_add_fuzzer(NAME deployment SOURCES deployment_fuzz.cpp DEPS sa::runtime SEEDS deployment)
sa_add_fuzzer(NAME task SOURCES task_fuzz.cpp DEPS sa::task SEEDS sim/tasks)
sa_add_fuzzer(NAME http_request SOURCES http_request_fuzz.cpp DEPS sa::camera_relay SEEDS tests/fuzz/http_request/seeds)

# The binary seeds' generator (not a fuzzer): see make_seeds.cpp.
add_executable(make_seeds EXCLUDE_FROM_ALL make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE sa::logger sa::cdr sa::idl yaml-cpp)

# `./sa fuzz` reads the list of targets from here.
get_property(targets GLOBAL PROPERTY SA_FUZZ_TARGETS)
string(REPLACE ";" "\n" targets "${targets}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/targets.txt "${targets}\n")
