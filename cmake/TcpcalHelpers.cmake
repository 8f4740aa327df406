# tcpcal_layer(NAME DEPS tcpcal_x ... [LIBS ...] [TEST_DEPS ...] [TEST_PROPERTIES key value ...])
#   Called from src/tcpcal/<NAME>/CMakeLists.txt. Builds the static library tcpcal_<NAME> from
#   every *.cc in the folder except *_test.cc, and (with tests on) one GoogleTest executable
#   <NAME>_test from every *_test.cc, whose cases ctest discovers when it runs. Globbing means
#   adding a file needs no CMake edit (CONFIGURE_DEPENDS re-globs at build time).
#   TEST_PROPERTIES are ctest properties given to every discovered case besides the label.
# tcpcal_unity(TARGET): compile TARGET in unity batches when TCPCAL_UNITY_BUILD is on. Files of
#   one target then share a translation unit: two of them may not define the same name in an
#   anonymous namespace (the shared helper belongs in a header of the layer that owns it).
function(tcpcal_unity target)
  if(TCPCAL_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON
      UNITY_BUILD_BATCH_SIZE ${TCPCAL_UNITY_BATCH_SIZE})
  endif()
endfunction()

function(tcpcal_layer name)
  cmake_parse_arguments(ARG "" "" "DEPS;LIBS;TEST_DEPS;TEST_PROPERTIES" ${ARGN})
  file(GLOB all_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
  set(lib_sources "")
  set(test_sources "")
  foreach(src IN LISTS all_sources)
    if(src MATCHES "_test\\.cc$")
      list(APPEND test_sources ${src})
    else()
      list(APPEND lib_sources ${src})
    endif()
  endforeach()
  add_library(tcpcal_${name} STATIC ${lib_sources})
  tcpcal_unity(tcpcal_${name})
  target_include_directories(tcpcal_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(tcpcal_${name} PRIVATE ${TCPCAL_WARNINGS})
  target_link_libraries(tcpcal_${name} PUBLIC ${ARG_DEPS} ${ARG_LIBS})
  set_property(GLOBAL APPEND PROPERTY TCPCAL_LAYER_TARGETS tcpcal_${name})

  if(TCPCAL_BUILD_TESTS AND test_sources)
    add_executable(${name}_test ${test_sources})
    tcpcal_unity(${name}_test)
    target_compile_options(${name}_test PRIVATE ${TCPCAL_WARNINGS})
    target_compile_definitions(${name}_test PRIVATE
      TCPCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TCPCAL_BINARY_DIR="${PROJECT_BINARY_DIR}")
    target_link_libraries(${name}_test PRIVATE tcpcal_${name} ${ARG_TEST_DEPS}
      GTest::gtest GTest::gmock GTest::gtest_main)
    gtest_discover_tests(${name}_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
      PROPERTIES LABELS ${name} ${ARG_TEST_PROPERTIES})
  endif()
endfunction()
