# libFuzzer targets: configured on their own (top-level -DTRUSMESH_FUZZ=ON,
# Clang), built and run by scripts/fuzz.sh in build-fuzz/.
#
# Only the readers under test are compiled here, instrumented for libFuzzer
# (coverage) and AddressSanitizer + UndefinedBehaviorSanitizer: the session
# and markups parsers, the mesh readers and what they call. That keeps this
# build to a minute instead of the whole project under ASan (core's CGAL code
# alone takes minutes). If io/ grows a dependency, the link fails here: add
# the source to the list below. VTK (STL, VTP) and nlohmann-json are system
# libraries: VTK's own code is not instrumented (libFuzzer still sees a crash
# or a bad free in it, ASan sees all allocations); nlohmann-json is
# header-only, so it is.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "TRUSMESH_FUZZ needs Clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOCore IOGeometry IOXML IOXMLParser)

set(TRUSMESH_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

add_library(trusmesh_readers_fuzz STATIC
  ${PROJECT_SOURCE_DIR}/core/session/session.cpp  # session_json: the contour source names
  ${PROJECT_SOURCE_DIR}/core/assist/speckle_filter.cpp  # session_json: the display's speckle filter names
  ${PROJECT_SOURCE_DIR}/io/atomic_file.cpp
  ${PROJECT_SOURCE_DIR}/io/json_util.cpp
  ${PROJECT_SOURCE_DIR}/io/markups_json.cpp
  ${PROJECT_SOURCE_DIR}/io/mesh_io.cpp
  ${PROJECT_SOURCE_DIR}/io/mesh/common.cpp
  ${PROJECT_SOURCE_DIR}/io/mesh/obj.cpp
  ${PROJECT_SOURCE_DIR}/io/mesh/ply.cpp
  ${PROJECT_SOURCE_DIR}/io/mesh/stl.cpp
  ${PROJECT_SOURCE_DIR}/io/mesh/vtk_session.cpp
  ${PROJECT_SOURCE_DIR}/io/mesh/vtp.cpp
  ${PROJECT_SOURCE_DIR}/io/mesh/vtp_guard.cpp
  ${PROJECT_SOURCE_DIR}/io/session_json.cpp
  ${PROJECT_SOURCE_DIR}/io/shape_model_io.cpp  # session_json: the shipped prior
  ${CMAKE_CURRENT_BINARY_DIR}/shipped_shape_model.cpp
  ${PROJECT_SOURCE_DIR}/vspring/mesh.cpp
  ${PROJECT_SOURCE_DIR}/vspring/shape_model.cpp
)
# The shipped shape model compiled in, as io/CMakeLists.txt does it.
include(${PROJECT_SOURCE_DIR}/io/shipped_model.cmake)
trusmesh_shipped_model_source(${CMAKE_CURRENT_BINARY_DIR}/shipped_shape_model.cpp)
target_include_directories(trusmesh_readers_fuzz PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(trusmesh_readers_fuzz PUBLIC ${TRUSMESH_FUZZ_FLAGS})
target_link_libraries(trusmesh_readers_fuzz PUBLIC Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json OpenSSL::Crypto ${VTK_LIBRARIES})

function(trusmesh_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE trusmesh_readers_fuzz)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

trusmesh_fuzzer(fuzz_session fuzz_session.cpp)
trusmesh_fuzzer(fuzz_markups fuzz_markups.cpp)
# The mesh readers: one source, one binary (and corpus) per format.
foreach(ext stl obj ply vtp)
  trusmesh_fuzzer(fuzz_mesh_${ext} fuzz_mesh.cpp)
  target_compile_definitions(fuzz_mesh_${ext} PRIVATE TRUSMESH_FUZZ_EXT="${ext}")
endforeach()
