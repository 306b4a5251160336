# The message types, compiled once into a static library (sa::idl) that every
# target links; idlc_generate's INTERFACE library would recompile the generated C
# in each consumer.
idlc_generate(TARGET sa_idl_generated FILES ${CMAKE_CURRENT_SOURCE_DIR}/sa_msgs.idl
  DEFAULT_EXTENSIBILITY final)

# The IDL text itself, for recordings (MCAP schema encoding `omgidl`).
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/sa_msgs.idl SA_IDL_TEXT)
configure_file(idl_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/idl_text.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS sa_msgs.idl)

add_library(sa_idl STATIC ${CMAKE_CURRENT_BINARY_DIR}/idl_text.cpp)
add_library(sa::idl ALIAS sa_idl)
target_link_libraries(sa_idl PUBLIC sa_idl_generated CycloneDDS::ddsc)
target_include_directories(sa_idl PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
