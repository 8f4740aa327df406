# The report's rendering check in headless Chromium (Debian's `chromium`), ctest label
# `chromium`, added by the top-level CMakeLists.txt. Not part of the report layer's globbed unit
# test: it needs a browser. Run: ctest -L chromium. It FAILS (never skips) when chromium is not
# installed.
add_executable(report_chromium_test report_chromium_test.cc)
target_compile_options(report_chromium_test PRIVATE ${TCPCAL_WARNINGS})
target_compile_definitions(report_chromium_test PRIVATE
  TCPCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TCPCAL_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(report_chromium_test PRIVATE tcpcal_report GTest::gtest GTest::gtest_main)
gtest_discover_tests(report_chromium_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
  PROPERTIES LABELS chromium TIMEOUT 300)
