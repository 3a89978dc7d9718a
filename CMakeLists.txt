cmake_minimum_required(VERSION 3.20)
project(trusmesh VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TRUSMESH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TRUSMESH_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(TRUSMESH_BUILD_STUDIO "Build the Qt/VTK studio (needs Qt5 and VTK's Qt module)" ON)
option(TRUSMESH_BUILD_PYTHON "Build the Python module (pybind11; docs/python.md)" ON)
# Checking builds (scripts/sanitize.sh, scripts/fuzz.sh; docs/formats.md
# "Fuzzing and sanitizers"), each in its own build folder:
option(TRUSMESH_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(TRUSMESH_FUZZ "Build only the libFuzzer targets of tests/fuzz (Clang), nothing else" OFF)

if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-Wall -Wextra -Wno-unused-parameter)
endif()

if(TRUSMESH_FUZZ)
  # A build of its own: only the file readers under test and their fuzzers
  # (tests/fuzz/CMakeLists.txt), not the rest of the project.
  add_subdirectory(tests/fuzz)
  return()
endif()
if(TRUSMESH_SANITIZE)
  # Every first-party object instrumented; the first error stops the program
  # (-fno-sanitize-recover: a UBSan report fails the test instead of scrolling by).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Layering (see README "Architecture"):
#   vspring -> Eigen only
#   core    -> vspring (+ CGAL for robust predicates), no Qt; in rooms, each a
#              library using only the rooms beneath it (core/CMakeLists.txt):
#              geometry < session < tools | assist | synthetic < study
#   io      -> core, VTK, ITK, nlohmann-json, no Qt
#   app     -> everything, the only place that knows Qt
if(TRUSMESH_BUILD_PYTHON AND NOT TRUSMESH_SANITIZE)
  # The libraries also go into the Python module (a shared object).
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
add_subdirectory(vspring)
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(app)

if(TRUSMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TRUSMESH_BUILD_PYTHON AND NOT TRUSMESH_SANITIZE)
  # Debian's interpreter, whose numpy and pytest come from apt (scripts/deps.sh).
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  add_subdirectory(python)
endif()
if(TRUSMESH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
