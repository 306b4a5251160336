# The plugin-facing skill interface alone (header-only, no SharedAssembly libraries):
# what a third-party skill plugin links.
add_library(sa_skill_api INTERFACE)
add_library(sa::skill_api ALIAS sa_skill_api)
target_include_directories(sa_skill_api INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(sa_skill_api INTERFACE cxx_std_20)

sa_add_library(NAME skill_library
  SOURCES src/builtin_skills.cpp src/skill_library.cpp
  PUBLIC_DEPS sa::skill_api sa::common
  PRIVATE_DEPS ${CMAKE_DL_LIBS})
sa_add_library(NAME skill_library_node
  SOURCES src/skill_library_node.cpp
  PUBLIC_DEPS sa::skill_library sa::runtime)
set_property(GLOBAL APPEND PROPERTY SA_COMPONENT_LIBRARIES sa::skill_library_node)
