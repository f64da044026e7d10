# Benchmarks are programs that print figures; they are built, not run by ctest.
#   accuracy_bench: tests/bench/accuracy_*.cpp   speed_bench: tests/bench/speed_*.cpp
foreach(bench accuracy speed)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${bench}_*.cpp)
  if(srcs)
    # The product's allocation policy (large blocks on huge pages) is the traverse executable's.
    add_executable(${bench}_bench ${srcs} ${PROJECT_SOURCE_DIR}/cli/huge_pages.cpp)
    target_include_directories(${bench}_bench PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${bench}_bench PRIVATE traverse_engine traverse_geo traverse_api
                          traverse_sim traverse_warnings nlohmann_json::nlohmann_json)
    target_compile_definitions(${bench}_bench PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endforeach()

# feature_query_bench: the feature reader over a store of 1 million steps (built once, cached),
# then over 10 million in PostGIS (a cluster of its own from tests/pg_cluster.py, or --postgres).
add_executable(feature_query_bench feature_query_bench.cpp)
target_include_directories(feature_query_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(feature_query_bench PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(feature_query_bench PRIVATE traverse_db traverse_warnings SQLite::SQLite3
                      Threads::Threads)
