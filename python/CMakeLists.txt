# The Python module `nerp` (pybind11, Debian python3-pybind11; docs/design.md §15): the C++
# extension _nerp is built into build/python/nerp/ beside the package's __init__.py, so that
# PYTHONPATH=build/python imports it; `cmake --install` puts the package into Python's
# platform site directory under the install prefix. Its tests (python/tests, pytest) run in
# ctest as python.pytest.
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Debian's interpreter, whose numpy and pytest install-deps.sh installs (not a pyenv or venv
  # python that PATH may put first).
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)
# NO_EXTRAS: no link-time optimisation (it relinks all of nerp's libraries serially, minutes on
# two cores, for a binding layer that only forwards calls).
pybind11_add_module(_nerp NO_EXTRAS module.cpp)
target_link_libraries(_nerp PRIVATE nerp_plan)
set_target_properties(_nerp PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/nerp
                                       CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
add_custom_command(TARGET _nerp POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/nerp/__init__.py
          ${CMAKE_BINARY_DIR}/python/nerp/__init__.py)

# cmake --install: the package into PREFIX/<this>/nerp (Debian's layout for python3 modules;
# put PREFIX/<this> on PYTHONPATH unless PREFIX is /usr).
set(NERP_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the Python package nerp, relative to the prefix")
install(TARGETS _nerp LIBRARY DESTINATION ${NERP_PYTHON_INSTALL_DIR}/nerp)
install(FILES nerp/__init__.py DESTINATION ${NERP_PYTHON_INSTALL_DIR}/nerp)

if(NERP_BUILD_TESTS)
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;NERP_SOURCE_DIR=${CMAKE_SOURCE_DIR};NERP_EXE=$<TARGET_FILE:nerp>")
endif()
