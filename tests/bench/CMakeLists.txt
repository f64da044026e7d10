# Benchmarks are programs that print figures; they are built, not run by ctest.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS bench_srcs)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE traverse_engine traverse_geo traverse_api traverse_sim
                        traverse_warnings)
endforeach()
