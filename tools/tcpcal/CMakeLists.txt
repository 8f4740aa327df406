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
