add_library(sa_test_support STATIC src/test_support.cpp src/test_components.cpp src/node_rig.cpp)
add_library(sa::test_support ALIAS sa_test_support)
target_include_directories(sa_test_support PUBLIC include)
target_link_libraries(sa_test_support PUBLIC sa::runtime GTest::gtest PRIVATE sa::warnings)
