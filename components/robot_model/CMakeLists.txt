sa_add_library(NAME robot_model
  SOURCES src/panda_description.cpp
  PUBLIC_DEPS Eigen3::Eigen)
