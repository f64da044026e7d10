# The review page (web/): `npm ci` when node_modules is missing or older than package-lock.json
# (scripts/install-deps.sh normally did it already, so a build stays offline), then `vite build`
# into ${CMAKE_BINARY_DIR}/web-dist, which `traverse serve` serves (compiled-in default web root).
# Before `npm ci`, check-engines.mjs refuses a lock with a package that needs a newer Node than
# Debian 12's (package.json engines.node): a newer Node here would not show it.
find_program(TRAVERSE_NODE node REQUIRED)
find_program(TRAVERSE_NPM npm REQUIRED)
find_program(TRAVERSE_FLOCK flock REQUIRED)
set(TRAVERSE_WEB_DIST ${CMAKE_BINARY_DIR}/web-dist)
set(_web ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(_web_deps_stamp ${CMAKE_BINARY_DIR}/generated/web-npm-ci.stamp)
# Build trees share web/node_modules: the lock file itself serialises their installs.
add_custom_command(OUTPUT ${_web_deps_stamp}
  COMMAND ${TRAVERSE_NODE} ${_web}/check-engines.mjs
  COMMAND ${TRAVERSE_FLOCK} ${_web}/package-lock.json sh -c
          "test node_modules/.package-lock.json -nt package-lock.json || ${TRAVERSE_NPM} ci --no-audit --no-fund --silent"
  COMMAND ${CMAKE_COMMAND} -E touch ${_web_deps_stamp}
  DEPENDS ${_web}/package-lock.json ${_web}/package.json ${_web}/check-engines.mjs
  WORKING_DIRECTORY ${_web}
  COMMENT "Review page: npm packages (web/package-lock.json)"
  VERBATIM)
file(GLOB_RECURSE _web_sources CONFIGURE_DEPENDS ${_web}/src/* ${_web}/public/*)
add_custom_command(OUTPUT ${TRAVERSE_WEB_DIST}/index.html
  COMMAND ${CMAKE_COMMAND} -E env TRAVERSE_WEB_OUT=${TRAVERSE_WEB_DIST}
          ${TRAVERSE_FLOCK} ${_web}/package-lock.json ${TRAVERSE_NPM} run --silent build
  DEPENDS ${_web_deps_stamp} ${_web_sources} ${_web}/index.html ${_web}/vite.config.js
  WORKING_DIRECTORY ${_web}
  COMMENT "Review page: vite build into ${TRAVERSE_WEB_DIST}"
  VERBATIM)
add_custom_target(traverse_web ALL DEPENDS ${TRAVERSE_WEB_DIST}/index.html)
# `cmake --build --target traverse` (make build, the Dockerfile) brings the page along.
add_dependencies(traverse traverse_web)
target_compile_definitions(traverse_server PRIVATE TRAVERSE_WEB_DIST="${TRAVERSE_WEB_DIST}"
                           TRAVERSE_VERSION="${PROJECT_VERSION}")
