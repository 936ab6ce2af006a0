# liblandopt_core: the model, the knee model, collocation and the IPOPT adapter.
# C11 + libm + IPOPT + SuiteSparse only (DESIGN.md section 2). Every .c here is part of it.
file(GLOB LO_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(landopt_core STATIC ${LO_CORE_SOURCES})
target_include_directories(landopt_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(landopt_core PUBLIC PkgConfig::IPOPT lo_suitesparse m)
