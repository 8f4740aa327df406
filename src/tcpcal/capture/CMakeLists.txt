# GigE Vision capture (Aravis 0.8, Debian's libaravis-dev) and the robot link server.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
# The live-cell tests stream 1280x1024 frames from two fake cameras over loopback UDP, whose
# receiving threads must keep up within Aravis's frame-retention time: two such cells at once
# on a loaded 2-core machine lost packets until no frame came. One at a time (the lock); other
# tests still run beside them.
tcpcal_layer(capture DEPS tcpcal_pipeline tcpcal_plan tcpcal_controller LIBS PkgConfig::ARAVIS
  TEST_DEPS tcpcal_sim TEST_PROPERTIES RESOURCE_LOCK fake_gige_cell)
if(TARGET capture_test)
  # The in-process fake GigE Vision cell of the tests (two Aravis fake cameras on loopback
  # addresses, serving images rendered by the simulator); not part of the library.
  target_sources(capture_test PRIVATE testing/fake_gige_cell.cc testing/loopback_aliases.cc)
  target_link_libraries(capture_test PRIVATE ${CMAKE_DL_LIBS})
endif()
