# Benchmarks (speed and accuracy claims live here, never in timed tests). Run them from a
# Release build: cmake -DTCPCAL_BUILD_BENCH=ON; BENCHMARKS.md has the commands and results.
#  - every <name>_bench.cc is one Google Benchmark executable <name>_bench (speed);
#  - calibrate_call times the C++ call behind tcpcal.calibrate (bench/python_overhead.py);
#  - accuracy, centre_accuracy, cluttered_scenes, functional_accuracy, gross_outliers,
#    tool_frame and verify_tip are plain programs printing markdown tables (accuracy against
#    ground truth and the Cramer-Rao bound, target picks among clutter, gross outliers named, the
#    tip's wander; they measure errors, not time);
#  - misfit_power_dump prints each trial's residuals and Jacobians for studies of the misfit
#    test's power (docs/solvers.md).
# All link every layer.
find_package(benchmark REQUIRED)
get_property(layer_targets GLOBAL PROPERTY TCPCAL_LAYER_TARGETS)

file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(src IN LISTS bench_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${TCPCAL_WARNINGS})
  target_link_libraries(${name} PRIVATE ${layer_targets} benchmark::benchmark)
endforeach()

find_package(Threads REQUIRED)
foreach(name IN ITEMS accuracy calibrate_call centre_accuracy cluttered_scenes functional_accuracy
                     gross_outliers misfit_power_dump tool_frame verify_tip)
  add_executable(${name} ${name}.cc)
  target_compile_options(${name} PRIVATE ${TCPCAL_WARNINGS})
  target_link_libraries(${name} PRIVATE ${layer_targets} Threads::Threads)
endforeach()
