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
trusmesh_test(template_test SOURCES template_test.cpp LIBS vspring)
trusmesh_test(deform_test SOURCES deform_test.cpp LIBS vspring)
trusmesh_test(validate_test SOURCES validate_test.cpp LIBS vspring)
# --- core ------------------------------------------------------------------
trusmesh_test(history_guidance_test SOURCES history_guidance_test.cpp LIBS trusmesh_core)
trusmesh_test(mesh_check_test SOURCES mesh_check_test.cpp LIBS trusmesh_core)
trusmesh_test(surface_distance_test SOURCES surface_distance_test.cpp LIBS trusmesh_core)
trusmesh_test(shapes_test SOURCES shapes_test.cpp LIBS trusmesh_core)
# --- io --------------------------------------------------------------------
find_package(nlohmann_json REQUIRED)  # the tests compare JSON documents
trusmesh_test(session_json_test SOURCES session_json_test.cpp LIBS trusmesh_io nlohmann_json::nlohmann_json)
trusmesh_test(mesh_io_test SOURCES mesh_io_test.cpp LIBS trusmesh_io)
trusmesh_test(label_surface_test SOURCES label_surface_test.cpp LIBS trusmesh_io trusmesh_core trusmesh_itk)
trusmesh_test(fit_accuracy_test SOURCES fit_accuracy_test.cpp LIBS trusmesh_io trusmesh_core trusmesh_itk)
trusmesh_test(synthetic_data_test SOURCES synthetic_data_test.cpp LIBS trusmesh_io trusmesh_core)
# --- app / command line ----------------------------------------------------
trusmesh_test(cli_test SOURCES cli_test.cpp LIBS trusmesh_io nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(cli_test trusmesh)  # runs the binary

# --- layering: a grep, so that a Qt include outside app/ fails the suite ----
add_test(NAME layering COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.sh ${PROJECT_SOURCE_DIR})
