# Benchmarks are programs that print figures; they are built, not run by ctest.
#   accuracy_bench: tests/bench/accuracy_*.cpp   speed_bench: tests/bench/speed_*.cpp
foreach(bench accuracy speed)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${bench}_*.cpp)
  if(srcs)
    add_executable(${bench}_bench ${srcs})
    target_include_directories(${bench}_bench PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${bench}_bench PRIVATE traverse_engine traverse_geo traverse_api
                          traverse_sim traverse_warnings)
    target_compile_definitions(${bench}_bench PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endforeach()
