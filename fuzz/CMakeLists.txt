# libFuzzer targets, one per parser family of outside input (docs/fuzzing.md). Configured only
# with -DTCPCAL_FUZZ=ON and clang (scripts/fuzz.sh): the top level then builds just the layers
# these need, instrumented with -fsanitize=fuzzer-no-link,address,undefined.
set(fuzz_targets
  fuzz_pose_file         # every --pose-format, and the --start pose string
  fuzz_measurement_csv   # observations.csv, points.csv
  fuzz_rig_yaml          # rig.yaml, one-file and two-file forms
  fuzz_dataset_manifest  # dataset.json
  fuzz_cell_json         # cell.json
  fuzz_history_db        # the history database
  fuzz_robot_link        # robot-link request lines
  fuzz_tool_data         # an existing ABB tooldata (--abb-tooldata)
  fuzz_board_spec        # --board
)
foreach(name IN LISTS fuzz_targets)
  add_executable(${name} ${name}.cc)
  target_compile_options(${name} PRIVATE ${TCPCAL_WARNINGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_pose_file PRIVATE tcpcal_dataset)
target_link_libraries(fuzz_measurement_csv PRIVATE tcpcal_dataset)
target_link_libraries(fuzz_rig_yaml PRIVATE tcpcal_camera)
target_link_libraries(fuzz_dataset_manifest PRIVATE tcpcal_dataset)
target_link_libraries(fuzz_cell_json PRIVATE tcpcal_dataset)
target_link_libraries(fuzz_history_db PRIVATE tcpcal_dataset)
target_link_libraries(fuzz_robot_link PRIVATE tcpcal_controller)
target_link_libraries(fuzz_tool_data PRIVATE tcpcal_controller)
target_link_libraries(fuzz_board_spec PRIVATE tcpcal_rig)
add_custom_target(fuzzers DEPENDS ${fuzz_targets})
