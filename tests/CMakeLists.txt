find_package(GTest REQUIRED)
add_subdirectory(support)
add_subdirectory(unit)
add_subdirectory(dds)
add_subdirectory(integration)
add_subdirectory(hostile)
if(SA_FUZZ)
  add_subdirectory(fuzz)
endif()

# The test binaries labelled unit or dds (and what they run, e.g. the sa tool): the sanitizer
# pass builds only these (cmake --build build-san --target unit_dds_tests).
get_property(unit_dds_tests GLOBAL PROPERTY SA_UNIT_DDS_TESTS)
add_custom_target(unit_dds_tests)
add_dependencies(unit_dds_tests ${unit_dds_tests})

# Issue 21's bound on function length (tools/function_lengths.py counts with universal-ctags).
add_test(NAME function_length_test
  COMMAND python3 ${CMAKE_SOURCE_DIR}/tools/function_lengths.py --over 120 components sim tools
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(function_length_test PROPERTIES LABELS style)
