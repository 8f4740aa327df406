# The CLI lands at build/tcpcal (README, DEVELOPERS.md).
add_executable(tcpcal_cli main.cc subcommands.cc)
set_target_properties(tcpcal_cli PROPERTIES OUTPUT_NAME tcpcal
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_options(tcpcal_cli PRIVATE ${TCPCAL_WARNINGS})
target_compile_definitions(tcpcal_cli PRIVATE TCPCAL_VERSION="${PROJECT_VERSION}")
target_include_directories(tcpcal_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tcpcal_cli PRIVATE tcpcal_util CLI11::CLI11)
