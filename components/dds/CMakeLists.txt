sa_add_library(NAME dds
  SOURCES src/component_status.cpp src/conversions.cpp src/endpoint.cpp src/error.cpp src/qos.cpp src/participant.cpp src/topic_registry.cpp
          src/waitset.cpp src/security.cpp
  PUBLIC_DEPS sa::common sa::idl CycloneDDS::ddsc
  PRIVATE_DEPS ${CMAKE_DL_LIBS})
