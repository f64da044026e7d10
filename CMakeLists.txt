cmake_minimum_required(VERSION 3.25)
project(traverse VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Release builds inline across translation units (the engine's hot path spans several files).
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION_RELEASE ON)

option(TRAVERSE_TESTS "Build the tests" ON)
option(TRAVERSE_BENCH "Build the benchmarks" ON)
option(TRAVERSE_FUZZ "Build the libFuzzer targets (clang; preset fuzz)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PROJ REQUIRED CONFIG)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(simdjson REQUIRED CONFIG)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)  # db: SHA-256 of raw uploads and tokens
find_package(ZLIB REQUIRED)     # server: gzip request bodies
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)  # api: Sensor Logger zip exports
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(GDAL CONFIG REQUIRED)  # server: exports (GPKG, GPX, KML, GeoJSON, CSV, FlatGeobuf, Shapefile)
find_package(EXPAT REQUIRED)        # server: WFS POST bodies (XML without external entities)
find_package(PostgreSQL REQUIRED)   # db: the PostgreSQL/PostGIS store (libpq)

# Warnings are errors in the project's own code only (third-party headers come in as SYSTEM).
add_library(traverse_warnings INTERFACE)
target_compile_options(traverse_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wconversion-null -Werror)
# GCC 12's link-time optimiser reports a false -Wstringop-overflow inside libstdc++'s
# char_traits (GCC bug 105651); the same code compiles clean without LTO.
target_link_options(traverse_warnings INTERFACE $<$<CONFIG:Release>:-Wno-stringop-overflow>)

# Every folder builds one library; sources are globbed so adding a file needs no CMake edit.
# server/ keeps its rooms (http, wfs, ogc, rest, jobs) in subfolders and db/ its PostgreSQL
# backend in postgres/, so they are globbed recursively; the other folders hold data or
# node_modules below them, which must not compile.
function(traverse_library name dir)
  cmake_parse_arguments(PARSE_ARGV 2 arg "RECURSE" "" "")
  if(arg_RECURSE)
    file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  else()
    file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  endif()
  add_library(${name} STATIC ${srcs} ${arg_UNPARSED_ARGUMENTS})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE traverse_warnings)
endfunction()

# The ground floor: ASCII text, number and UTC-time parsing that every layer but the engine uses.
traverse_library(traverse_base base)

# engine/data/ holds generated tables (tools/README.md), compiled in one by one.
traverse_library(traverse_engine engine
                 ${CMAKE_CURRENT_SOURCE_DIR}/engine/data/motion_dictionary_data.cpp)
target_link_libraries(traverse_engine PUBLIC Eigen3::Eigen)

include(geo/wmm/wmm.cmake)
traverse_library(traverse_geo geo ${TRAVERSE_WMM_SOURCE})
target_link_libraries(traverse_geo PUBLIC traverse_engine PRIVATE traverse_base PROJ::proj)

traverse_library(traverse_api api)
target_link_libraries(traverse_api PUBLIC traverse_engine traverse_geo PRIVATE traverse_base
                      nlohmann_json::nlohmann_json simdjson::simdjson PkgConfig::LIBZIP)

traverse_library(traverse_db db RECURSE)
target_link_libraries(traverse_db PRIVATE traverse_base SQLite::SQLite3 PostgreSQL::PostgreSQL
                      OpenSSL::Crypto Threads::Threads)

traverse_library(traverse_sim sim)
target_link_libraries(traverse_sim PUBLIC traverse_engine PRIVATE traverse_api)

# The OpenAPI description is written in YAML and served as JSON.
set(TRAVERSE_OPENAPI_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/openapi_json.cpp)
add_custom_command(OUTPUT ${TRAVERSE_OPENAPI_CPP}
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/yaml_to_cpp.py
          ${CMAKE_CURRENT_SOURCE_DIR}/api/openapi.yaml ${TRAVERSE_OPENAPI_CPP} kOpenApiJson
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/api/openapi.yaml ${CMAKE_CURRENT_SOURCE_DIR}/scripts/yaml_to_cpp.py
  COMMENT "OpenAPI document (api/openapi.yaml) as JSON")
traverse_library(traverse_server server RECURSE ${TRAVERSE_OPENAPI_CPP})
# GCC 12 reports a false -Wmismatched-new-delete on Asio's recycled coroutine frames (the frame
# is allocated and freed by the same awaitable_frame_base operators) when sanitizers are on.
set_source_files_properties(server/http/server.cpp server/http/listener.cpp PROPERTIES COMPILE_OPTIONS
                            -Wno-mismatched-new-delete)
target_link_libraries(traverse_server PUBLIC traverse_db traverse_api traverse_geo traverse_engine
                      PRIVATE traverse_base nlohmann_json::nlohmann_json Boost::headers ZLIB::ZLIB
                      Threads::Threads GDAL::GDAL EXPAT::EXPAT PROJ::proj)

file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(traverse ${cli_srcs})
target_link_libraries(traverse PRIVATE traverse_server traverse_db traverse_engine traverse_geo
                      traverse_api traverse_sim traverse_base traverse_warnings)
include(web/web.cmake)  # the review page, built with npm and served by traverse serve

# tools/: programs for the developers that regenerate data the repository ships (tools/README.md).
add_executable(learn_motion_dictionary tools/learn_motion_dictionary.cpp)
target_link_libraries(learn_motion_dictionary PRIVATE traverse_sim traverse_engine traverse_warnings)
target_compile_definitions(learn_motion_dictionary PRIVATE
                           TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(TRAVERSE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TRAVERSE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
