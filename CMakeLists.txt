cmake_minimum_required(VERSION 3.25)
project(millkin VERSION 0.1.0 LANGUAGES C CXX)

# Release unless told otherwise: the engine is numerical code and is only meaningful optimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# ON: AddressSanitizer + UndefinedBehaviorSanitizer; "thread": ThreadSanitizer (build-tsan/, docs/server.md).
option(MILLKIN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (or \"thread\")" OFF)
# The libFuzzer targets of tests/fuzz (clang only; scripts/fuzz.sh builds them in build-fuzz/).
option(MILLKIN_FUZZ "Build the libFuzzer targets, everything instrumented with ASan/UBSan (clang)" OFF)
option(MILLKIN_BUILD_TESTS "Build the unit and integration tests" ON)
option(MILLKIN_BUILD_BENCH "Build the benchmarks" ON)
# Empty: the portable x86-64 baseline (what CI, the Docker image and Debian's peers are built for).
# "native" or "x86-64-v3" (AVX2 + FMA) compiles everything for that CPU (binaries then need it); the
# portable build already runs the DEM's hot loops as x86-64-v3 clones where the CPU has it (dem/hot_loop.hpp).
set(MILLKIN_ARCH "" CACHE STRING "CPU to compile for (-march=...); empty for the portable baseline")

add_compile_options(-Wall -Wextra)
if(MILLKIN_ARCH)
  add_compile_options(-march=${MILLKIN_ARCH})
  add_compile_definitions(MILLKIN_ARCH_SET)  # no run-time dispatch of hot loops (dem/hot_loop.hpp)
endif()
if(MILLKIN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MILLKIN_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(MILLKIN_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(MILLKIN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # GCC 12 reports -Wmaybe-uninitialized false positives inside libstdc++ <regex> (used by valijson) only
  # when instrumented; the Release build keeps the warning.
  add_compile_options(-Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_subdirectory(engine)
add_subdirectory(server)
add_subdirectory(client)

if(MILLKIN_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MILLKIN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
