# sa::sim_physics unit tests: physics asserted against independent computations.
# One binary per *_test.cpp; the per-task insertion suite takes longer.
file(GLOB SIM_PHYSICS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${SIM_PHYSICS_TESTS})
  get_filename_component(stem ${src} NAME_WE)
  set(timeout 120)
  if(stem STREQUAL "insertion_test")
    set(timeout 300)
  endif()
  sa_add_test(NAME sim_${stem} SOURCES ${src} DEPS sa::sim_physics sa::robot_model LABELS unit TIMEOUT ${timeout})
endforeach()
