# The `sa` command. Every file in commands/ registers one subcommand (SA_COMMAND).
file(GLOB SA_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
get_property(SA_ALL_LIBRARIES GLOBAL PROPERTY SA_ALL_LIBRARIES)
add_executable(sa main.cpp command.cpp checks.cpp ${SA_COMMAND_SOURCES})
target_include_directories(sa PRIVATE include)
target_link_libraries(sa PRIVATE sa::warnings sa::common CLI11::CLI11 spdlog::spdlog Threads::Threads
  ${SA_ALL_LIBRARIES})
