add_subdirectory(cli)

# The dashboard: clients/web/build.mjs writes clients/web/dist/ (served by landoptd at /) from
# src/ and node_modules/uplot. Node is needed at build time only; scripts/setup runs `npm ci`.
find_program(LO_NODE node)
set(LO_WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/web)
if(LO_NODE AND EXISTS ${LO_WEB_DIR}/node_modules/uplot/dist/uPlot.iife.min.js)
  file(GLOB LO_WEB_SOURCES CONFIGURE_DEPENDS ${LO_WEB_DIR}/src/*)
  add_custom_command(
    OUTPUT ${LO_WEB_DIR}/dist/app.js ${LO_WEB_DIR}/dist/index.html
    COMMAND ${LO_NODE} ${LO_WEB_DIR}/build.mjs ${LO_WEB_DIR}/dist
    DEPENDS ${LO_WEB_SOURCES} ${LO_WEB_DIR}/build.mjs ${LO_WEB_DIR}/package-lock.json
    COMMENT "Building the dashboard (clients/web/dist)"
    VERBATIM)
  add_custom_target(landopt_web ALL DEPENDS ${LO_WEB_DIR}/dist/app.js ${LO_WEB_DIR}/dist/index.html)
else()
  message(WARNING "landopt: the dashboard is not built: needs node and `npm ci` in clients/web "
                  "(scripts/setup does both)")
endif()
