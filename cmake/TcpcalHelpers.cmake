# tcpcal_add_layer(NAME SOURCES a.cc b.cc DEPS tcpcal_x ... [PUBLIC_LIBS ...])
#   One static library per layer, named tcpcal_<NAME>, with include root src/.
function(tcpcal_add_layer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LIBS" ${ARGN})
  add_library(tcpcal_${name} STATIC ${ARG_SOURCES})
  target_include_directories(tcpcal_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(tcpcal_${name} PRIVATE ${TCPCAL_WARNINGS})
  target_link_libraries(tcpcal_${name} PUBLIC ${ARG_DEPS} ${ARG_LIBS})
endfunction()

# tcpcal_add_test(NAME SOURCES a_test.cc ... DEPS tcpcal_x ... [LABELS ...])
#   A GoogleTest executable whose cases ctest discovers when it runs (not at build time).
function(tcpcal_add_test name)
  if(NOT TCPCAL_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${TCPCAL_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    TCPCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TCPCAL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${ARG_LABELS}")
endfunction()
