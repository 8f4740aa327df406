# The CLI lands at build/tcpcal (README, DEVELOPERS.md). Every .cc here is one subcommand (plus
# main.cc and the registry); each registers itself, so adding one needs no edit elsewhere.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(tcpcal_cli ${cli_sources})
set_target_properties(tcpcal_cli PROPERTIES OUTPUT_NAME tcpcal
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_options(tcpcal_cli PRIVATE ${TCPCAL_WARNINGS})
target_compile_definitions(tcpcal_cli PRIVATE TCPCAL_VERSION="${PROJECT_VERSION}")
target_include_directories(tcpcal_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
get_property(layer_targets GLOBAL PROPERTY TCPCAL_LAYER_TARGETS)
target_link_libraries(tcpcal_cli PRIVATE ${layer_targets} CLI11::CLI11 nlohmann_json::nlohmann_json)
