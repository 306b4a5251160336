# sa::logger: the DDS-free core (CDR header parsing, loss tracking, episodes and health,
# the MCAP recording writer with episode staging, recording summary and recovery).
# sa::logger_node: the Recorder (DDS readers, dds_takecdr), the `logger` component, the
# sample codec (Cyclone's serializer on a private domain) and playback; the benchmark is in
# tools/bench.
sa_add_library(NAME logger
  SOURCES
    src/cdr_header.cpp
    src/topic_filter.cpp
    src/loss_tracker.cpp
    src/episode.cpp
    src/block_queue.cpp
    src/recording_writer.cpp
    src/recording_info.cpp
    src/recording_recover.cpp
  PUBLIC_DEPS sa::common sa::mcap Threads::Threads)

sa_add_library(NAME logger_node
  SOURCES
    src/recorder.cpp
    src/logger_node.cpp
    src/sample_codec.cpp
    src/player.cpp
  PUBLIC_DEPS sa::logger sa::runtime sa::dds sa::idl)
set_property(GLOBAL APPEND PROPERTY SA_COMPONENT_LIBRARIES sa::logger_node)
