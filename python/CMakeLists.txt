# The Python module `trusmesh` (issue 23; docs/python.md): pybind11 over the
# same libraries as the command line. Built into build/python/trusmesh/, so
# that `PYTHONPATH=build/python python3 -c "import trusmesh"` works from the
# build folder; `cmake --install` puts the package into Python's site folder.
set(PYBIND11_FINDPYTHON ON)
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND OR NOT Python3_FOUND)
  message(STATUS "trusmesh Python module: pybind11 or Python 3 development files not found (scripts/deps.sh installs them); skipped")
  return()
endif()
set(pkg ${CMAKE_BINARY_DIR}/python/trusmesh)
pybind11_add_module(_trusmesh src/module.cpp ${PROJECT_SOURCE_DIR}/app/cli/truth.cpp)
target_include_directories(_trusmesh PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(_trusmesh PRIVATE trusmesh_io trusmesh_core vspring)
set_target_properties(_trusmesh PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${pkg})
foreach(f __init__.py __init__.pyi py.typed)
  configure_file(trusmesh/${f} ${pkg}/${f} COPYONLY)
endforeach()
install(TARGETS _trusmesh LIBRARY DESTINATION ${Python3_SITEARCH}/trusmesh)
install(FILES trusmesh/__init__.py trusmesh/__init__.pyi trusmesh/py.typed DESTINATION ${Python3_SITEARCH}/trusmesh)
if(TRUSMESH_BUILD_TESTS)
  # pytest from Debian (python3-pytest), with the interpreter the module was built for.
  add_test(NAME python_module
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_module PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;TRUSMESH_CLI=$<TARGET_FILE:trusmesh>;TRUSMESH_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    LABELS cli)
endif()
