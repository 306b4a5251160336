sa_add_test(NAME camera_renderer_test SOURCES renderer_test.cpp DEPS sa::camera_relay LABELS unit)
sa_add_test(NAME camera_jpeg_test SOURCES jpeg_test.cpp DEPS sa::camera_relay LABELS unit)
sa_add_test(NAME camera_frame_source_test SOURCES frame_source_test.cpp DEPS sa::camera_relay LABELS unit)
sa_add_test(NAME camera_v4l2_test SOURCES v4l2_test.cpp DEPS sa::camera_relay LABELS unit)
sa_add_test(NAME camera_frame_monitor_test SOURCES frame_monitor_test.cpp DEPS sa::camera_relay LABELS unit)
# Label rates: they assert frame rates, out of reach of sanitized code (several times slower),
# so the sanitizer pass leaves them out.
sa_add_test(NAME camera_relay_dds_test SOURCES relay_dds_test.cpp DEPS sa::camera_relay_node sa::test_support
  LABELS dds rates TIMEOUT 120 RUN_SERIAL)
sa_add_test(NAME camera_viewer_test SOURCES viewer_test.cpp DEPS sa::camera_relay_node sa::test_support
  LABELS dds rates TIMEOUT 120)
sa_add_test(NAME camera_relay_node_test SOURCES camera_relay_node_test.cpp DEPS sa::camera_relay_node sa::task sa::test_support
  LABELS dds)
# The viewer page (CameraViewer::index_html) from the node library; no DDS traffic.
sa_add_test(NAME camera_http_server_test SOURCES http_server_test.cpp DEPS sa::camera_relay_node LABELS unit TIMEOUT 60)
