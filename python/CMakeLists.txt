# The Python module `tcpcal` (docs/python.md): the pybind11 extension `tcpcal._tcpcal` built from
# the binding files here, with the pure-Python package python/tcpcal/ (its __init__.py and the
# type stubs) copied beside it, so that build/python/ is importable: PYTHONPATH=build/python.
# Debian's python3-numpy and python3-pytest are installed for /usr/bin/python3, which is preferred
# over any other python3 on PATH.
# A sanitizer build leaves it out: an ASan-instrumented extension cannot be loaded into the
# uninstrumented interpreter. CI's Release stage (make test) builds and tests it.
if(TCPCAL_SANITIZE)
  message(STATUS "TCPCAL_SANITIZE: building without the Python module")
  return()
endif()
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
if(Python3_FOUND)
  find_package(pybind11 2.10 CONFIG QUIET)
endif()
set(have_pytest OFF)
if(Python3_FOUND)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest" RESULT_VARIABLE pytest_import_result
    OUTPUT_QUIET ERROR_QUIET)
  if(pytest_import_result EQUAL 0)
    set(have_pytest ON)
  endif()
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND OR NOT have_pytest)
  if(TCPCAL_REQUIRE_TESTS)
    message(FATAL_ERROR "pybind11, the Python headers, NumPy or pytest not found for "
                        "${Python3_EXECUTABLE} (the Python module): run scripts/install-deps.sh --test")
  endif()
  message(STATUS "pybind11, NumPy or pytest not found: building without the Python module")
  return()
endif()

set(TCPCAL_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
file(GLOB binding_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
# NO_EXTRAS: no link-time optimisation of the bindings (a long serial link for glue code).
pybind11_add_module(tcpcal_python MODULE NO_EXTRAS ${binding_sources})
tcpcal_unity(tcpcal_python)
set_target_properties(tcpcal_python PROPERTIES OUTPUT_NAME _tcpcal
  LIBRARY_OUTPUT_DIRECTORY ${TCPCAL_PYTHON_DIR}/tcpcal)
target_compile_options(tcpcal_python PRIVATE ${TCPCAL_WARNINGS})
target_compile_definitions(tcpcal_python PRIVATE TCPCAL_VERSION="${PROJECT_VERSION}")
target_include_directories(tcpcal_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
get_property(layer_targets GLOBAL PROPERTY TCPCAL_LAYER_TARGETS)
target_link_libraries(tcpcal_python PRIVATE ${layer_targets} nlohmann_json::nlohmann_json)

# The pure-Python part of the package, copied on every build (a changed file is picked up).
file(GLOB package_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tcpcal/*)
add_custom_command(TARGET tcpcal_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${package_files} ${TCPCAL_PYTHON_DIR}/tcpcal/
  COMMENT "Copying the tcpcal package into ${TCPCAL_PYTHON_DIR}")

# The pytest suite (ctest label python) runs the module against the built CLI on the same inputs.
# A run that collects no test exits 5, which ctest counts as a failure.
add_test(NAME python_tests
  COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
add_test(NAME python_example
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python_calibrate.py)
set_tests_properties(python_tests python_example PROPERTIES LABELS python
  ENVIRONMENT "PYTHONPATH=${TCPCAL_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1;TCPCAL_CLI=$<TARGET_FILE:tcpcal_cli>;TCPCAL_TEST_TMP=${PROJECT_BINARY_DIR}/python_test_tmp")
