cmake_minimum_required(VERSION 3.25)
project(tcpcal VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The layers' static libraries are also linked into the Python module (python/), a shared
# object, so they are compiled position-independent (on x86-64 as fast as the default PIE).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(TCPCAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TCPCAL_BUILD_TESTS "Build the unit tests" ON)
option(TCPCAL_BUILD_BENCH "Build the benchmarks" ON)
option(TCPCAL_REQUIRE_TESTS "Fail the configure when the test tools are missing" OFF)
# Each layer's library and the CLI compile as a few "unity" translation units (CMake's
# UNITY_BUILD: the folder's .cc files included into one file per batch), so Eigen, Ceres, OpenCV,
# nlohmann-json and CLI11 are parsed and their shared templates instantiated once per batch instead
# of once per file (docs/architecture.md, "Build time"). OFF compiles file by file, which is what
# to use when editing one file again and again.
option(TCPCAL_UNITY_BUILD "Compile the libraries and the CLI in unity batches" ON)
set(TCPCAL_UNITY_BATCH_SIZE 8 CACHE STRING "Source files per unity translation unit")
option(TCPCAL_FUZZ "Build the libFuzzer targets of fuzz/ (clang; scripts/fuzz.sh) and only them" OFF)
if(TCPCAL_FUZZ)
  # A separate build (build-fuzz) of the layers the parsers live in, every object instrumented
  # for coverage and checked by ASan + UBSan; no tests, no CLI, no benchmarks (docs/fuzzing.md).
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TCPCAL_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  set(TCPCAL_BUILD_TESTS OFF)
  set(TCPCAL_BUILD_BENCH OFF)
  # The same checks as TCPCAL_SANITIZE below, and for the same reasons without alignment and null.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=alignment,null
                      -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings are errors for our own code only (third-party headers come in as SYSTEM).
# -Wno-restrict: GCC 12 false positive on std::string concatenation (GCC bug 105329).
set(TCPCAL_WARNINGS -Wall -Wextra -Wpedantic -Werror)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND TCPCAL_WARNINGS -Wno-restrict)  # clang has no such warning and rejects the flag
endif()
if(TCPCAL_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # In a unity file every source is an included file, so GCC takes a class defined in a .cc that
  # holds a member of an anonymous-namespace type (a pimpl's Impl) for one defined in a header.
  list(APPEND TCPCAL_WARNINGS -Wno-subobject-linkage)
endif()
if(TCPCAL_SANITIZE)
  # GCC 12 reports -Wmaybe-uninitialized false positives inside libstdc++'s <regex> when the
  # sanitizers instrument it at -O1; the Release build keeps the warning as an error.
  list(APPEND TCPCAL_WARNINGS -Wno-maybe-uninitialized)
  # UBSan's `alignment` and `null` checks instrument every Eigen reference and double the
  # compile time of our Eigen/Ceres-heavy code (calib/maximum_likelihood.cc: 50 s vs 27 s CPU
  # with ASan), which CI's time budget cannot carry. What they would catch is still caught:
  # Eigen's own assertions (live: NDEBUG is unset) check the alignment of its vectorised
  # objects, and ASan reports a null dereference as a SEGV with its stack.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=alignment,null
                      -fno-omit-frame-pointer -fno-sanitize-recover=all)
  # Eigen switches to its own offset ("handmade") aligned allocation when it sees
  # __SANITIZE_ADDRESS__, but the Ceres library Debian ships was compiled without it and frees
  # Eigen buffers with plain free(): one Eigen template instantiated both ways (ODR) makes ASan
  # report a bad free inside ceres::Covariance. Tell our code what is true of glibc on x86-64
  # (and of ASan's allocator): malloc is already 16-byte aligned.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d features2d)
find_package(Ceres 2.1 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
if(TCPCAL_BUILD_TESTS)
  # `make demo` configures without installing the test tools: then the tests are left out (and
  # `make test`, which installs them, configures with them). Asked for explicitly, they must be
  # there.
  find_package(GTest QUIET)
  if(NOT GTest_FOUND)
    if(TCPCAL_REQUIRE_TESTS)
      message(FATAL_ERROR "GoogleTest not found: run scripts/install-deps.sh --test")
    endif()
    message(STATUS "GoogleTest not found: building without the tests")
    set(TCPCAL_BUILD_TESTS OFF)
  else()
    include(GoogleTest)
    enable_testing()
  endif()
endif()

include(cmake/TcpcalHelpers.cmake)

# Layers, bottom to top (docs/architecture.md). Each links only the ones below it.
set(TCPCAL_LAYERS util geometry camera robot tool vision rig calib sim plan controller dataset pipeline
    report capture)
if(TCPCAL_FUZZ)
  # The parsers' layers and what they link (dataset is the highest).
  set(TCPCAL_LAYERS util geometry camera robot tool vision rig calib sim controller dataset)
endif()
foreach(layer IN LISTS TCPCAL_LAYERS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/tcpcal/${layer}/CMakeLists.txt)
    add_subdirectory(src/tcpcal/${layer})
  endif()
endforeach()

if(TCPCAL_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()
add_subdirectory(tools/tcpcal)
# The Python module `tcpcal` (python/, docs/python.md) is built with the tests: `make test` builds
# and tests it, `make demo` does not need it.
if(TCPCAL_BUILD_TESTS)
  add_subdirectory(python)
endif()
# The report's rendering check needs Debian's chromium (scripts/install-deps.sh); label chromium.
if(TCPCAL_BUILD_TESTS AND TARGET tcpcal_report)
  add_subdirectory(src/tcpcal/report/chromium)
endif()
# Benchmarks are configured but not part of `all`: `make test` does not pay for them, and
# `make bench` builds the `benchmarks` target (every executable of bench/).
if(TCPCAL_BUILD_BENCH)
  find_package(benchmark QUIET)  # libbenchmark-dev comes with the test tools (install-deps --test)
endif()
if(TCPCAL_BUILD_BENCH AND benchmark_FOUND AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench EXCLUDE_FROM_ALL)
  get_property(bench_targets DIRECTORY bench PROPERTY BUILDSYSTEM_TARGETS)
  add_custom_target(benchmarks DEPENDS ${bench_targets})
endif()
