# The CLI lands at build/tcpcal (README, DEVELOPERS.md). Every .cc here is one subcommand (plus
# main.cc, the registry and shared flag helpers); each registers itself, so adding one needs no
# edit elsewhere. *_test.cc files are the command-line tests, which run the built binary.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(FILTER cli_sources EXCLUDE REGEX "_test\\.cc$")
add_executable(tcpcal_cli ${cli_sources})
tcpcal_unity(tcpcal_cli)
set_target_properties(tcpcal_cli PROPERTIES OUTPUT_NAME tcpcal
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_options(tcpcal_cli PRIVATE ${TCPCAL_WARNINGS})
# The CLI is glue (flags, one library call, printing): nothing in it is worth -O3. Its files are
# a third of `make demo`'s compile time, half of it code generation for the header-only CLI11
# each includes; -O1 takes a third off each (docs/architecture.md, "Build time"). It comes after
# the build type's -O3 on the command line, so it wins.
target_compile_options(tcpcal_cli PRIVATE $<$<CONFIG:Release>:-O1>)
target_compile_definitions(tcpcal_cli PRIVATE TCPCAL_VERSION="${PROJECT_VERSION}")
target_include_directories(tcpcal_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
get_property(layer_targets GLOBAL PROPERTY TCPCAL_LAYER_TARGETS)
target_link_libraries(tcpcal_cli PRIVATE ${layer_targets} CLI11::CLI11 nlohmann_json::nlohmann_json)

if(TCPCAL_BUILD_TESTS)
  file(GLOB cli_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  # capture_cli_test.cc has a binary of its own (below).
  list(FILTER cli_test_sources EXCLUDE REGEX "capture_cli_test\\.cc$")
  add_executable(cli_test ${cli_test_sources})
  tcpcal_unity(cli_test)
  target_compile_options(cli_test PRIVATE ${TCPCAL_WARNINGS})
  target_compile_definitions(cli_test PRIVATE TCPCAL_CLI="$<TARGET_FILE:tcpcal_cli>"
    TCPCAL_BINARY_DIR="${PROJECT_BINARY_DIR}" TCPCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(cli_test PRIVATE nlohmann_json::nlohmann_json Eigen3::Eigen GTest::gtest
    GTest::gtest_main)
  add_dependencies(cli_test tcpcal_cli)
  gtest_discover_tests(cli_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
    PROPERTIES LABELS cli)
endif()

if(TCPCAL_BUILD_TESTS AND TARGET capture_test)
  # `tcpcal capture` against two Aravis fake GigE Vision cameras: they run in the test process
  # (with the loopback aliases linked in), tcpcal in a child process with the same aliases
  # preloaded from this module, so its discovery sees them on 127.0.0.2 and up.
  set(capture_testing ${PROJECT_SOURCE_DIR}/src/tcpcal/capture/testing)
  add_library(tcpcal_loopback_aliases MODULE ${capture_testing}/loopback_aliases.cc)
  target_link_libraries(tcpcal_loopback_aliases PRIVATE ${CMAKE_DL_LIBS})
  add_executable(capture_cli_test capture_cli_test.cc ${capture_testing}/fake_gige_cell.cc
    ${capture_testing}/loopback_aliases.cc)
  target_compile_options(capture_cli_test PRIVATE ${TCPCAL_WARNINGS})
  target_compile_definitions(capture_cli_test PRIVATE TCPCAL_CLI="$<TARGET_FILE:tcpcal_cli>"
    TCPCAL_BINARY_DIR="${PROJECT_BINARY_DIR}" TCPCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TCPCAL_LOOPBACK_ALIASES="$<TARGET_FILE:tcpcal_loopback_aliases>")
  target_link_libraries(capture_cli_test PRIVATE tcpcal_capture GTest::gtest GTest::gtest_main
    ${CMAKE_DL_LIBS})
  add_dependencies(capture_cli_test tcpcal_cli tcpcal_loopback_aliases)
  gtest_discover_tests(capture_cli_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
    PROPERTIES LABELS cli RESOURCE_LOCK fake_gige_cell)
endif()
