# Finds landopt's external libraries. Every missing one stops configuration with the Debian
# package that provides it, so a person on a fresh machine knows what to install (or runs
# scripts/setup, which installs all of them).
find_package(PkgConfig QUIET)
if(NOT PKG_CONFIG_FOUND)
  message(FATAL_ERROR "pkg-config not found: apt-get install pkg-config (or run scripts/setup)")
endif()

function(lo_require_pkg var module debpkg)
  pkg_check_modules(${var} QUIET IMPORTED_TARGET ${module})
  if(NOT ${var}_FOUND)
    message(FATAL_ERROR "${module} not found: apt-get install ${debpkg} (or run scripts/setup)")
  endif()
  message(STATUS "landopt: ${module} ${${var}_VERSION}")
endfunction()

lo_require_pkg(IPOPT ipopt coinor-libipopt-dev)
lo_require_pkg(JANSSON jansson libjansson-dev)
lo_require_pkg(MHD libmicrohttpd libmicrohttpd-dev)
lo_require_pkg(SQLITE sqlite3 libsqlite3-dev)
lo_require_pkg(CURL libcurl libcurl4-openssl-dev)

# SuiteSparse on Debian 12 ships neither a CMake config nor pkg-config files for KLU: find it.
find_path(KLU_INCLUDE_DIR klu.h PATHS /usr/include/suitesparse)
find_library(KLU_LIBRARY klu)
find_library(AMD_LIBRARY amd)
find_library(COLAMD_LIBRARY colamd)
find_library(BTF_LIBRARY btf)
find_library(SSCONFIG_LIBRARY suitesparseconfig)
if(NOT KLU_INCLUDE_DIR OR NOT KLU_LIBRARY OR NOT AMD_LIBRARY OR NOT COLAMD_LIBRARY OR NOT BTF_LIBRARY)
  message(FATAL_ERROR "SuiteSparse KLU not found: apt-get install libsuitesparse-dev (or run scripts/setup)")
endif()
add_library(lo_suitesparse INTERFACE)
target_include_directories(lo_suitesparse INTERFACE ${KLU_INCLUDE_DIR})
target_link_libraries(lo_suitesparse INTERFACE ${KLU_LIBRARY} ${BTF_LIBRARY} ${AMD_LIBRARY}
                      ${COLAMD_LIBRARY} ${SSCONFIG_LIBRARY})
message(STATUS "landopt: SuiteSparse KLU ${KLU_LIBRARY}")
