# libFuzzer targets over everything that reads bytes from outside: the upload parsers (and the
# engine behind them), the zip reader, the live-push messages, the walls files and the WFS and
# OGC API query parsers. Built only with -DTRAVERSE_FUZZ=ON and clang (preset "fuzz"); a crash
# they find becomes a regression case in the unit or server tests. See tests/fuzz/README.md.
set(_fuzz_flags -fsanitize=fuzzer,address,undefined)
function(traverse_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE traverse_warnings ${ARGN})
  target_link_options(${name} PRIVATE ${_fuzz_flags})
endfunction()
traverse_fuzzer(fuzz_upload traverse_api traverse_geo traverse_engine)
traverse_fuzzer(fuzz_zip traverse_api)
traverse_fuzzer(fuzz_push traverse_api traverse_engine)
traverse_fuzzer(fuzz_engine traverse_engine)
traverse_fuzzer(fuzz_walls traverse_api)
# The query parsers alone, not the whole server library (its Asio coroutines need GCC here).
set(_server ${PROJECT_SOURCE_DIR}/server)
traverse_fuzzer(fuzz_wfs traverse_db traverse_geo traverse_api traverse_base EXPAT::EXPAT)
target_sources(fuzz_wfs PRIVATE ${_server}/wfs/request.cpp ${_server}/wfs/xml.cpp
               ${_server}/wfs/filter.cpp ${_server}/wfs/gml_geometry.cpp ${_server}/wfs/crs.cpp
               ${_server}/wfs/exception.cpp ${_server}/wfs/xml_writer.cpp ${_server}/http/http.cpp)
traverse_fuzzer(fuzz_oapif traverse_geo traverse_api traverse_base)
# The CRS offer (crs_offer.cpp) is the WFS's too: it reads CRS names with wfs/crs.cpp.
target_sources(fuzz_oapif PRIVATE ${_server}/ogc/params.cpp ${_server}/crs_offer.cpp
               ${_server}/wfs/crs.cpp ${_server}/wfs/exception.cpp ${_server}/wfs/xml_writer.cpp
               ${_server}/http/http.cpp)
add_custom_target(fuzzers DEPENDS fuzz_upload fuzz_engine fuzz_zip fuzz_push fuzz_walls fuzz_wfs fuzz_oapif)
