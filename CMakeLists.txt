# landopt: one build for the core library, the JSON API layer, the daemon and the CLI.
# Layout and module boundaries: DESIGN.md section 2 (clients -> server -> api -> core).
cmake_minimum_required(VERSION 3.18)
project(landopt VERSION 0.1.0 LANGUAGES C)

option(LANDOPT_TESTS "Build the tests and register them with ctest" ON)
option(LANDOPT_BENCH "Build the benchmarks under bench/" ON)
option(LANDOPT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LANDOPT_WERROR "Treat compiler warnings as errors" OFF)
option(LANDOPT_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS ON) # POSIX and GNU extensions: fork, clock_gettime, strdup
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(LANDOPT_WERROR)
  add_compile_options(-Werror)
endif()
if(LANDOPT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(LandoptDeps)

# LANDOPT_SOURCE_DIR is not among them: the libraries and the daemon know no source tree (the
# reference data are compiled in, api/CMakeLists.txt); the CLI's local commands and the tests
# get it as their own definition.
add_compile_definitions(LANDOPT_VERSION="${PROJECT_VERSION}")

add_subdirectory(core)
add_subdirectory(api)
add_subdirectory(server)
add_subdirectory(clients)
add_subdirectory(tools)
if(LANDOPT_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LANDOPT_BENCH)
  add_subdirectory(bench)
endif()
