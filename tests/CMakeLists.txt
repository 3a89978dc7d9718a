find_package(GTest REQUIRED)
include(GoogleTest)

# The sanitized build (scripts/sanitize.sh, TRUSMESH_SANITIZE) builds and runs
# the tests of every unit and of every file reader, but not the tests that
# only repeat, many times over and at 5-8x the cost under ASan, code that
# those already run: the studies and accuracy sweeps (many fits), the
# phantom's image statistics (many phantoms) and the CLI runs of them.
# Those still run in the normal suite. They are marked NOT_SANITIZED below;
# docs/formats.md, "Time", has the figures.
# The test programs' own files are compiled for compile time, not speed: a
# test body is calls into the code under test and assertions, and GCC's
# higher levels spend most of their time on those long functions of gtest
# macros. The code under test (vspring, core, io, app libraries) keeps the
# build's level. -O1 in the normal build (instead of -O3: 17.4 -> 11.1 s of
# CPU for session_json_test.cpp), -O0 in the sanitized one (instead of -O1:
# 33.2 -> 18.2 s; scripts/compile_cost.sh measures it), with the same test
# times (docs/formats.md, "Time").
# Benchmarks keep the build's level. TRUSMESH_TEST_OPT="" keeps it for tests too.
if(TRUSMESH_SANITIZE)
  set(_test_opt_default -O0)
elseif(CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo|MinSizeRel)$")
  set(_test_opt_default -O1)
else()
  set(_test_opt_default "")  # Debug: as built
endif()
set(TRUSMESH_TEST_OPT "${_test_opt_default}" CACHE STRING "Optimisation flag for the test programs' own files (empty: the build type's)")
# trusmesh_test(NAME SOURCES a.cpp b.cpp LIBS x y [LABELS l] [NOT_SANITIZED])
function(trusmesh_test name)
  cmake_parse_arguments(T "NOT_SANITIZED" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if(TRUSMESH_SANITIZE AND T_NOT_SANITIZED)
    return()
  endif()
  add_executable(${name} ${T_SOURCES})
  target_compile_options(${name} PRIVATE ${TRUSMESH_TEST_OPT})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    TRUSMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TRUSMESH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    TRUSMESH_CLI="$<TARGET_FILE:trusmesh>")
  if(TRUSMESH_SANITIZE)
    # Listed when ctest runs, not after each link: the build does not start
    # every sanitized binary once more.
    gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST)
  else()
    gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# --- vspring ---------------------------------------------------------------
trusmesh_test(template_test SOURCES template_test.cpp LIBS vspring)
trusmesh_test(deform_test SOURCES deform_test.cpp LIBS vspring)
trusmesh_test(nearest_points_test SOURCES nearest_points_test.cpp LIBS vspring)  # the shape prior's k-d tree against brute force
trusmesh_test(validate_test SOURCES validate_test.cpp LIBS vspring)
# --- core ------------------------------------------------------------------
trusmesh_test(history_guidance_test SOURCES history_guidance_test.cpp LIBS trusmesh_core)
trusmesh_test(mesh_check_test SOURCES mesh_check_test.cpp LIBS trusmesh_core)
trusmesh_test(surface_distance_test SOURCES surface_distance_test.cpp LIBS trusmesh_core)
trusmesh_test(shapes_test SOURCES shapes_test.cpp LIBS trusmesh_core)
trusmesh_test(phantom_test SOURCES phantom_test.cpp LIBS trusmesh_core NOT_SANITIZED)
trusmesh_test(slice_plane_test SOURCES slice_plane_test.cpp LIBS trusmesh_core)
trusmesh_test(drawing_tool_test SOURCES drawing_tool_test.cpp LIBS trusmesh_core)
trusmesh_test(plane_sampling_test SOURCES plane_sampling_test.cpp LIBS trusmesh_core)
trusmesh_test(window_level_test SOURCES window_level_test.cpp LIBS trusmesh_core)
trusmesh_test(contour_list_test SOURCES contour_list_test.cpp LIBS trusmesh_core)
trusmesh_test(evaluate_test SOURCES evaluate_test.cpp LIBS trusmesh_core)
trusmesh_test(voxelize_test SOURCES voxelize_test.cpp LIBS trusmesh_core)
trusmesh_test(rbf_surface_test SOURCES rbf_surface_test.cpp LIBS trusmesh_core)
trusmesh_test(parallel_test SOURCES parallel_test.cpp LIBS trusmesh_core)
trusmesh_test(study_test SOURCES study_test.cpp LIBS trusmesh_core)  # the study runner in-process
# --- io --------------------------------------------------------------------
find_package(nlohmann_json REQUIRED)  # the tests compare JSON documents
trusmesh_test(session_json_test SOURCES session_json_test.cpp LIBS trusmesh_io nlohmann_json::nlohmann_json)
trusmesh_test(mesh_io_test SOURCES mesh_io_test.cpp LIBS trusmesh_io ZLIB::ZLIB)  # zlib: compressed VTP cases
trusmesh_test(iso_surface_test SOURCES iso_surface_test.cpp LIBS trusmesh_io trusmesh_core)
trusmesh_test(json_util_test SOURCES json_util_test.cpp LIBS trusmesh_io nlohmann_json::nlohmann_json)
trusmesh_test(phantom_metadata_json_test SOURCES phantom_metadata_json_test.cpp LIBS trusmesh_io trusmesh_core nlohmann_json::nlohmann_json)
trusmesh_test(phantom_visibility_test SOURCES phantom_visibility_test.cpp LIBS trusmesh_io trusmesh_core)  # issue 12: the phantom's difficulty and visibility
trusmesh_test(label_surface_test SOURCES label_surface_test.cpp LIBS trusmesh_io trusmesh_core trusmesh_itk)
trusmesh_test(image_io_test SOURCES image_io_test.cpp LIBS trusmesh_io trusmesh_core)
trusmesh_test(dicom_series_test SOURCES dicom_series_test.cpp LIBS trusmesh_io trusmesh_core trusmesh_itk)
add_dependencies(dicom_series_test trusmesh)  # runs `trusmesh info DIR`
trusmesh_test(fit_accuracy_test SOURCES fit_accuracy_test.cpp LIBS trusmesh_io trusmesh_core trusmesh_itk NOT_SANITIZED)
trusmesh_test(fit_anatomy_test SOURCES fit_anatomy_test.cpp LIBS trusmesh_io trusmesh_core trusmesh_itk NOT_SANITIZED)
trusmesh_test(shape_prior_test SOURCES shape_prior_test.cpp LIBS trusmesh_io trusmesh_core)  # issue 11
trusmesh_test(prior_cli_test SOURCES prior_cli_test.cpp LIBS trusmesh_io nlohmann_json::nlohmann_json LABELS cli NOT_SANITIZED)
if(TARGET prior_cli_test)
  add_dependencies(prior_cli_test trusmesh)
endif()
trusmesh_test(synthetic_data_test SOURCES synthetic_data_test.cpp LIBS trusmesh_io trusmesh_core)
# --- app / command line ----------------------------------------------------
trusmesh_test(cli_test SOURCES cli_test.cpp LIBS trusmesh_io nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(cli_test trusmesh)  # runs the binary
trusmesh_test(phantom_cli_test SOURCES phantom_cli_test.cpp LIBS trusmesh_io LABELS cli NOT_SANITIZED)
if(TARGET phantom_cli_test)  # runs `trusmesh phantom`
  add_dependencies(phantom_cli_test trusmesh)
endif()
# issue 3: info / sample / eval / study / the committed phantom (tests/support/cli_run.h runs the binary)
trusmesh_test(info_cli_test SOURCES info_cli_test.cpp LIBS trusmesh_io trusmesh_core nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(info_cli_test trusmesh)
find_package(ZLIB REQUIRED)  # bad_input_test gzips a cut .nii.gz
trusmesh_test(bad_input_test SOURCES bad_input_test.cpp LIBS trusmesh_io trusmesh_core ZLIB::ZLIB LABELS cli)
add_dependencies(bad_input_test trusmesh)  # every case runs the binary
# Its tables give each case only the fields it needs (the rest default).
target_compile_options(bad_input_test PRIVATE -Wno-missing-field-initializers)
trusmesh_test(session_image_test SOURCES session_image_test.cpp LIBS trusmesh_io trusmesh_core LABELS cli)
add_dependencies(session_image_test trusmesh)  # `fit` with a moved or changed image
trusmesh_test(sample_cli_test SOURCES sample_cli_test.cpp LIBS trusmesh_io trusmesh_core nlohmann_json::nlohmann_json LABELS cli NOT_SANITIZED)
if(TARGET sample_cli_test)
  add_dependencies(sample_cli_test trusmesh)
endif()
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel FiltersModeling)  # vtkHausdorffDistancePointSetFilter
trusmesh_test(eval_cli_test SOURCES eval_cli_test.cpp LIBS trusmesh_io nlohmann_json::nlohmann_json ${VTK_LIBRARIES} LABELS cli NOT_SANITIZED)
if(TARGET eval_cli_test)
  add_dependencies(eval_cli_test trusmesh)
endif()
trusmesh_test(study_cli_test SOURCES study_cli_test.cpp LIBS trusmesh_io LABELS cli NOT_SANITIZED)
if(TARGET study_cli_test)
  add_dependencies(study_cli_test trusmesh)
endif()
trusmesh_test(phantom_data_test SOURCES phantom_data_test.cpp LIBS trusmesh_io trusmesh_core nlohmann_json::nlohmann_json LABELS cli NOT_SANITIZED)
if(TARGET phantom_data_test)
  add_dependencies(phantom_data_test trusmesh)
endif()

# --- issue 6: saves that survive a SIGKILL; 3D Slicer interoperability ------
add_executable(atomic_writer_helper atomic_writer_helper.cpp)  # a writer the test kills mid-save
target_link_libraries(atomic_writer_helper PRIVATE trusmesh_io)
trusmesh_test(atomic_save_test SOURCES atomic_save_test.cpp LIBS trusmesh_io LABELS cli)
target_compile_definitions(atomic_save_test PRIVATE TRUSMESH_ATOMIC_WRITER="$<TARGET_FILE:atomic_writer_helper>")
add_dependencies(atomic_save_test atomic_writer_helper trusmesh)
trusmesh_test(slicer_interop_test SOURCES slicer_interop_test.cpp LIBS trusmesh_io nlohmann_json::nlohmann_json LABELS cli)
trusmesh_test(fuzz_findings_test SOURCES fuzz_findings_test.cpp LIBS trusmesh_io LABELS cli)  # tests/fuzz/corpus/*/finding-*, also through `trusmesh check`
add_dependencies(slicer_interop_test trusmesh)

# --- issue 10: contour uncertainty in sessions and `trusmesh fit --uncertainty`; conflicts in the report ---
trusmesh_test(uncertainty_cli_test SOURCES uncertainty_cli_test.cpp LIBS trusmesh_io trusmesh_core nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(uncertainty_cli_test trusmesh)  # runs `trusmesh fit`

# --- the studio's Qt-free models (app/studio/model): headless, also without the studio ---
if(TARGET trusmesh_studio_model)
  trusmesh_test(document_test SOURCES document_test.cpp LIBS trusmesh_studio_model)
  trusmesh_test(export_jobs_test SOURCES export_jobs_test.cpp LIBS trusmesh_studio_model)
endif()

# --- studio (app/studio) ----------------------------------------------------
# The reslicer test is VTK only (headless); the GUI tests (label gui) need an
# X server: scripts/test.sh runs them under xvfb-run with Mesa llvmpipe.
if(TARGET trusmesh_studio)
  trusmesh_test(slice_reslicer_test SOURCES slice_reslicer_test.cpp LIBS trusmesh_reslice trusmesh_core)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Test)
  # tests/support: the studio fixture (test volumes, waits, mouse/key helpers,
  # the window) and the one main() of the GUI tests (QApplication, this run's folder).
  add_library(trusmesh_gui_test_support STATIC support/studio_fixture.cpp support/gui_test_main.cpp support/private_display.cpp)
  target_link_libraries(trusmesh_gui_test_support PUBLIC trusmesh_studio trusmesh_io Qt5::Test GTest::gtest)
  target_compile_options(trusmesh_gui_test_support PRIVATE ${TRUSMESH_TEST_OPT})
  # trusmesh_gui_test(NAME SOURCES a.cpp LIBS x y): label gui, main() from tests/support.
  function(trusmesh_gui_test name)
    cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
    add_executable(${name} ${T_SOURCES})
    target_compile_options(${name} PRIVATE ${TRUSMESH_TEST_OPT})
    target_link_libraries(${name} PRIVATE trusmesh_gui_test_support ${T_LIBS})
    target_compile_definitions(${name} PRIVATE
      TRUSMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      TRUSMESH_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
      TRUSMESH_CLI="$<TARGET_FILE:trusmesh>")
    gtest_discover_tests(${name} PROPERTIES LABELS gui DISCOVERY_TIMEOUT 60)
  endfunction()
  trusmesh_gui_test(studio_gui_test SOURCES studio_gui_test.cpp LIBS trusmesh_studio trusmesh_io Qt5::Test)
  target_compile_definitions(studio_gui_test PRIVATE TRUSMESH_STUDIO="$<TARGET_FILE:trusmesh-studio>")
  add_dependencies(studio_gui_test trusmesh-studio)  # one test runs the binary (--screenshot)
  # The window around the views: 3D rotation and marker, status bar, File menu, loading, crossings.
  trusmesh_gui_test(studio_view_gui_test SOURCES studio_view_gui_test.cpp LIBS trusmesh_studio trusmesh_io Qt5::Test)
  # The live fit (app/studio/fit/live_fit.h): runs `trusmesh fit` and `trusmesh-studio --benchmark-fit`.
  trusmesh_gui_test(studio_fit_gui_test SOURCES studio_fit_gui_test.cpp LIBS trusmesh_studio trusmesh_io nlohmann_json::nlohmann_json Qt5::Test)
  target_compile_definitions(studio_fit_gui_test PRIVATE TRUSMESH_STUDIO="$<TARGET_FILE:trusmesh-studio>")
  add_dependencies(studio_fit_gui_test trusmesh-studio trusmesh)
  # Exports, Slicer markups, recovery after a SIGKILL (runs trusmesh-studio and trusmesh check/fit).
  trusmesh_gui_test(studio_export_gui_test SOURCES studio_export_gui_test.cpp
    LIBS trusmesh_studio trusmesh_io trusmesh_core nlohmann_json::nlohmann_json Qt5::Test)
  target_compile_definitions(studio_export_gui_test PRIVATE TRUSMESH_STUDIO="$<TARGET_FILE:trusmesh-studio>")
  add_dependencies(studio_export_gui_test trusmesh-studio trusmesh)
endif()

# --- layering: a grep, so that a Qt include outside app/ fails the suite ----
add_test(NAME layering COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.sh ${PROJECT_SOURCE_DIR})

# --- issue 12: assisted contouring (speckle reduction, boundary detector) ----
trusmesh_test(speckle_test SOURCES speckle_test.cpp LIBS trusmesh_io trusmesh_core)
trusmesh_test(boundary_detector_test SOURCES boundary_detector_test.cpp LIBS trusmesh_io trusmesh_core)
# issue 12: the assist loop in-process and `trusmesh assist`
trusmesh_test(assist_test SOURCES assist_test.cpp LIBS trusmesh_io trusmesh_core)
trusmesh_test(assist_cli_test SOURCES assist_cli_test.cpp LIBS trusmesh_io trusmesh_core nlohmann_json::nlohmann_json LABELS cli NOT_SANITIZED)
if(TARGET assist_cli_test)  # runs `trusmesh phantom` and `trusmesh assist`
  add_dependencies(assist_cli_test trusmesh)
endif()
trusmesh_test(contour_snap_test SOURCES contour_snap_test.cpp LIBS trusmesh_io trusmesh_core)  # issue 12: snapping strokes (core/assist/contour_snap.h)
# issue 12: Propose contours in the studio (P, Enter, a click, Esc; app/studio/assist/proposal.h)
if(TARGET trusmesh_studio)
  trusmesh_gui_test(studio_assist_gui_test SOURCES studio_assist_gui_test.cpp LIBS trusmesh_studio trusmesh_io trusmesh_core Qt5::Test)
endif()
# issue 12: snapping in Draw mode (G) and View > Speckle reduction (K) in the studio (app/studio/assist/snapping.h)
if(TARGET trusmesh_studio)
  trusmesh_gui_test(studio_snap_speckle_gui_test SOURCES studio_snap_speckle_gui_test.cpp
    LIBS trusmesh_studio trusmesh_io trusmesh_core nlohmann_json::nlohmann_json Qt5::Test)
  target_compile_definitions(studio_snap_speckle_gui_test PRIVATE TRUSMESH_STUDIO="$<TARGET_FILE:trusmesh-studio>")
  add_dependencies(studio_snap_speckle_gui_test trusmesh-studio)  # one test runs the binary (--speckle)
endif()
# issue 11: `trusmesh prior render|plot`, the prior's pictures (VTK offscreen: an X display, label gui)
trusmesh_test(prior_pictures_gui_test SOURCES prior_pictures_gui_test.cpp LIBS ZLIB::ZLIB LABELS gui NOT_SANITIZED)
if(TARGET prior_pictures_gui_test)
  add_dependencies(prior_pictures_gui_test trusmesh)
endif()
