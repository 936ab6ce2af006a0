# Benchmarks: each bench_*.c is a program that prints its figures (run by hand, never by ctest).
file(GLOB LO_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.c)
foreach(src ${LO_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE landopt_api)
endforeach()
