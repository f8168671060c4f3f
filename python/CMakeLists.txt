# python/: the `facet` Python module — python/facet/__init__.py (the documented surface) over
# _facet, the compiled core (module.cpp: pybind11 + numpy, Debian's python3-pybind11). Built into
# build/python/facet/, so that PYTHONPATH=build/python makes `import facet` work; its pytest
# tests (python/tests/) run under ctest, one test per file.
# Debian's own interpreter, which has python3-numpy and python3-pybind11, even where another
# python3 (pyenv, a venv) comes first on PATH; -DPython_EXECUTABLE=... picks another.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(_facet MODULE module.cpp)
target_link_libraries(_facet PRIVATE facet_compress facet_brdf)
set_target_properties(_facet PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/facet)
configure_file(facet/__init__.py ${PROJECT_BINARY_DIR}/python/facet/__init__.py COPYONLY)

if(FACET_BUILD_TESTS)
  file(GLOB _py_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(_t ${_py_tests})
    if(NOT EXISTS "${_t}")  # a piece of a file name with a semicolon, which CMake's lists split
      message(FATAL_ERROR "python/tests: a test file's name holds a semicolon (${_t} is part of it); rename it")
    endif()
    get_filename_component(_name ${_t} NAME_WE)
    add_test(NAME "python: ${_name}" COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${_t})
    set_tests_properties("python: ${_name}" PROPERTIES TIMEOUT 600 ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;FACET_EXECUTABLE=$<TARGET_FILE:facet>;FACET_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg")
  endforeach()
endif()
