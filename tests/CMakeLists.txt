find_package(GTest REQUIRED)
include(GoogleTest)

# trusmesh_test(NAME SOURCES a.cpp b.cpp LIBS x y [LABELS l])
function(trusmesh_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    TRUSMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TRUSMESH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    TRUSMESH_CLI="$<TARGET_FILE:trusmesh>")
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

# --- vspring ---------------------------------------------------------------
# --- core ------------------------------------------------------------------
# --- io --------------------------------------------------------------------
# --- app / command line ----------------------------------------------------
