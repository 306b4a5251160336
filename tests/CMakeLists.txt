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
