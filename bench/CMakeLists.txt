# Google Benchmark micro-benchmarks: every <name>_bench.cc here is one executable <name>_bench
# linking every layer (speed claims live here, never in timed tests). Run them from a Release
# build: cmake -DTCPCAL_BUILD_BENCH=ON, then e.g. build/bench/render_bench.
find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
get_property(layer_targets GLOBAL PROPERTY TCPCAL_LAYER_TARGETS)
foreach(src IN LISTS bench_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${TCPCAL_WARNINGS})
  target_link_libraries(${name} PRIVATE ${layer_targets} benchmark::benchmark)
endforeach()
