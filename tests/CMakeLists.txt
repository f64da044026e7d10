find_package(GTest REQUIRED)
include(GoogleTest)

# A real PostgreSQL with PostGIS for the tests of the PostgreSQL store (tests/pg_cluster.py):
# started once before the tests that need it, stopped after them. Its admin URI is in
# TRAVERSE_TEST_PG_DIR/uri; without PostgreSQL installed the start says so and those tests skip.
set(TRAVERSE_TEST_PG_DIR ${CMAKE_BINARY_DIR}/pg-cluster)
add_test(NAME postgres.start COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pg_cluster.py
         start ${TRAVERSE_TEST_PG_DIR})
add_test(NAME postgres.stop COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/pg_cluster.py
         stop ${TRAVERSE_TEST_PG_DIR})
set_tests_properties(postgres.start PROPERTIES FIXTURES_SETUP postgres TIMEOUT 120)
set_tests_properties(postgres.stop PROPERTIES FIXTURES_CLEANUP postgres)

# One test executable per folder under test: tests/unit/<folder>_*.cpp.
foreach(lib base engine geo api sim db server)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${lib}_*.cpp)
  if(srcs)
    add_executable(${lib}_tests ${srcs})
    target_link_libraries(${lib}_tests PRIVATE traverse_${lib} traverse_warnings GTest::gtest_main)
    target_include_directories(${lib}_tests PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(${lib}_tests PRIVATE
      TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    gtest_discover_tests(${lib}_tests DISCOVERY_TIMEOUT 60 PROPERTIES FIXTURES_REQUIRED postgres
                         ENVIRONMENT TRAVERSE_TEST_PG_DIR=${TRAVERSE_TEST_PG_DIR})
  endif()
endforeach()
if(TARGET server_tests)  # the executable's allocation policy, tested where it is linked in
  target_sources(server_tests PRIVATE ${PROJECT_SOURCE_DIR}/cli/huge_pages.cpp)
endif()
if(TARGET geo_tests)
  target_link_libraries(geo_tests PRIVATE PROJ::proj)
endif()

# End to end: the real `traverse` executable on simulated walks and on ../shared/data.
file(GLOB e2e_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/*.cpp)
if(e2e_srcs)
  add_executable(e2e_tests ${e2e_srcs})
  target_link_libraries(e2e_tests PRIVATE traverse_engine traverse_geo traverse_api traverse_sim
                        traverse_warnings nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(e2e_tests PRIVATE TRAVERSE_BIN="$<TARGET_FILE:traverse>"
                             TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(e2e_tests traverse)
  gtest_discover_tests(e2e_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

# The server, over HTTP: tests/server/test_*.py start the real `traverse serve` (Python's
# standard library only; Debian's python3). The suites below run a second time on the
# PostgreSQL store (server.NAME.postgres: TRAVERSE_TEST_STORE=postgres, a fresh database per
# server; tests/server/harness.py), skipped without a cluster: the REST API, faults and
# crashes, push, tokens and the building's walls (every write facet), exports (GDAL reading
# PostGIS), and the GIS clients, the WFS checklist, spatial filters, altitude datums, streamed
# pages, query bounds, upload bounds and SQL injection (the PostGIS feature reader).
# test_instances (two instances behind nginx on one database) and test_backends_agree (the
# same uploads to a GeoPackage server and a PostgreSQL one answer alike) run as the PostgreSQL
# registration only. The
# others stay on the GeoPackage: the HTTP layer and the CLI do not depend on the store
# (hardening_http, mutations), and demo reads the GeoPackage file itself.
set(TRAVERSE_PG_SERVER_SUITES test_rest test_faults test_push test_tokens test_building_walls
    test_export test_instances test_backends_agree test_gdal_owslib test_qgis test_checklist test_spatial_filters
    test_altitude_datum test_streaming test_injection test_hardening_queries
    test_hardening_uploads)
file(GLOB server_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/server/test_*.py)
foreach(t ${server_tests})
  get_filename_component(name ${t} NAME_WE)
  set(env "TRAVERSE_BIN=$<TARGET_FILE:traverse>;TRAVERSE_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1;TRAVERSE_TEST_PG_DIR=${TRAVERSE_TEST_PG_DIR}")
  if(NOT name MATCHES "^test_(instances|backends_agree)$")
    add_test(NAME server.${name} COMMAND /usr/bin/python3 -m unittest -v ${name}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/server)
    set_tests_properties(server.${name} PROPERTIES TIMEOUT 900 FIXTURES_REQUIRED postgres
                         ENVIRONMENT "${env}")
  endif()
  if(name IN_LIST TRAVERSE_PG_SERVER_SUITES)
    add_test(NAME server.${name}.postgres COMMAND /usr/bin/python3 -m unittest -v ${name}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/server)
    set_tests_properties(server.${name}.postgres PROPERTIES TIMEOUT 900 FIXTURES_REQUIRED
                         postgres ENVIRONMENT "${env};TRAVERSE_TEST_STORE=postgres"
                         SKIP_REGULAR_EXPRESSION "PostgreSQL unavailable")
  endif()
endforeach()

if(TRAVERSE_BENCH)
  add_subdirectory(bench)
endif()

# The review page in headless Chromium (playwright-core from web/node_modules) against the real
# `traverse serve`; skips with a message when /usr/bin/chromium is missing. Screenshots go to
# test-artifacts/.
if(TARGET traverse_web)
  add_test(NAME web.review COMMAND node --test --test-reporter=spec
           ${CMAKE_CURRENT_SOURCE_DIR}/web/review.test.mjs)
  set_tests_properties(web.review PROPERTIES TIMEOUT 600 ENVIRONMENT
    "TRAVERSE_BIN=$<TARGET_FILE:traverse>;TRAVERSE_WEB_DIST=${TRAVERSE_WEB_DIST};TRAVERSE_SOURCE_DIR=${PROJECT_SOURCE_DIR};TRAVERSE_ARTIFACTS=${CMAKE_BINARY_DIR}/test-artifacts")
  # The altitude profile's datums (plain node: the module imports nothing).
  add_test(NAME web.altitude_datum COMMAND node --test --test-reporter=spec
           ${CMAKE_CURRENT_SOURCE_DIR}/web/altitude_datum.test.mjs)
  # The page when the server's disk is full (a tmpfs it mounts: skips without the right to).
  add_test(NAME web.storage COMMAND node --test --test-reporter=spec
           ${CMAKE_CURRENT_SOURCE_DIR}/web/storage.test.mjs)
  set_tests_properties(web.storage PROPERTIES TIMEOUT 300 ENVIRONMENT
    "TRAVERSE_BIN=$<TARGET_FILE:traverse>;TRAVERSE_WEB_DIST=${TRAVERSE_WEB_DIST};TRAVERSE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
