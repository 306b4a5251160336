sa_add_library(NAME robot_model
  SOURCES src/panda_description.cpp src/robot_model.cpp src/tool.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS sa::common)
