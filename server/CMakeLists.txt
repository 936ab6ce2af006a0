# landoptd: HTTP (libmicrohttpd), routes, the SQLite job store, the worker pool.
# The daemon's sources other than main.c also form a library so the tests and fuzzers link them.
file(GLOB LO_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
list(REMOVE_ITEM LO_SERVER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.c)
if(LO_SERVER_SOURCES)
  add_library(landopt_server STATIC ${LO_SERVER_SOURCES})
  target_include_directories(landopt_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(landopt_server PUBLIC landopt_api PkgConfig::MHD PkgConfig::SQLITE)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.c)
  add_executable(landoptd main.c)
  target_link_libraries(landoptd PRIVATE landopt_server)
endif()
