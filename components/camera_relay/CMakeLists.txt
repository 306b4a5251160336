# sa::camera_relay: the DDS-free core (renderer, scene, frame sources, JPEG, receive
# statistics, the MJPEG HTTP server). sa::camera_relay_node: the camera_relay and
# camera_monitor components and the live viewer (DDS); the benchmark is in tools/bench.
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)

sa_add_library(NAME camera_relay
  SOURCES
    src/image.cpp
    src/renderer.cpp
    src/meshes.cpp
    src/scene.cpp
    src/jpeg.cpp
    src/image_io.cpp
    src/encoder.cpp
    src/frame_source.cpp
    src/v4l2.cpp
    src/frame_monitor.cpp
    src/http_server.cpp
  PUBLIC_DEPS sa::common sa::robot_model Eigen3::Eigen Threads::Threads
  PRIVATE_DEPS PkgConfig::TURBOJPEG PkgConfig::LIBPNG)

sa_add_library(NAME camera_relay_node
  SOURCES
    src/camera_relay_node.cpp
    src/camera_viewer.cpp
  PUBLIC_DEPS sa::camera_relay sa::runtime sa::task)
set_property(GLOBAL APPEND PROPERTY SA_COMPONENT_LIBRARIES sa::camera_relay_node)
