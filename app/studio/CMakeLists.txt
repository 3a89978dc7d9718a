# trusmesh-studio: the Qt5 + VTK (QVTKOpenGLNativeWidget) workstation.
# trusmesh_reslice: VTK only (no Qt), so its tests run headless.
# trusmesh_studio_model (model/CMakeLists.txt, added by app/): the Qt-free
# models (the document, the export jobs), tested headless.
# trusmesh_studio: everything but main(), linked by the GUI tests.
# Folders: views/ (the 2D and 3D views, their shared state, reslicing, VTK
# helpers), panels/ (the contour and fit panels, their wheel guard), fit/ (the live fit: worker,
# overlays, wiring), assist/ (assisted contouring: proposing, snapping, the
# detector's slice), model/ (the Qt-free document models); here the wiring:
# main_window, the session model, exports, recovery, the benchmarks, main().
find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets Concurrent)
# Debian's VTK 9.1 exports VTK::mpi linking MPI::MPI_C; nothing here uses
# MPI, but the target must exist or generating this directory fails.
if(NOT TARGET MPI::MPI_C)
  add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()
find_package(VTK REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonMath ImagingCore
  GUISupportQt RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
  InteractionStyle InteractionWidgets)

add_library(trusmesh_reslice STATIC views/slice_reslicer.cpp)
target_link_libraries(trusmesh_reslice PUBLIC trusmesh_core VTK::CommonCore VTK::CommonDataModel VTK::ImagingCore)

add_library(trusmesh_studio STATIC
  benchmark.cpp
  fit_benchmark.cpp
  export_actions.cpp
  main_window.cpp
  recovery.cpp
  session_model.cpp
  panels/contour_panel.cpp
  panels/fit_panel.cpp
  panels/wheel_guard.cpp
  fit/fit_overlays.cpp
  fit/fit_worker.cpp
  fit/live_fit.cpp
  views/render_setup.cpp
  views/slice_coordinator.cpp
  views/slice_view_widget.cpp
  views/volume_view_widget.cpp
  views/vtk_helpers.cpp
)
set_target_properties(trusmesh_studio PROPERTIES AUTOMOC ON)
target_compile_definitions(trusmesh_studio PRIVATE TRUSMESH_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_link_libraries(trusmesh_studio PUBLIC trusmesh_studio_model trusmesh_reslice trusmesh_io trusmesh_core
  Qt5::Widgets Qt5::Concurrent ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS trusmesh_studio MODULES ${VTK_LIBRARIES})

add_executable(trusmesh-studio main.cpp)
target_compile_definitions(trusmesh-studio PRIVATE TRUSMESH_VERSION="${PROJECT_VERSION}")
target_link_libraries(trusmesh-studio PRIVATE trusmesh_studio)
vtk_module_autoinit(TARGETS trusmesh-studio MODULES ${VTK_LIBRARIES})

# Propose contours (P, issue 12): the boundary detector's runs on the current slice.
target_sources(trusmesh_studio PRIVATE assist/proposal.cpp)

# View > Speckle reduction and snapping in Draw mode (issue 12): the detector's
# slice and beam shared by proposing and snapping, and the snap controller (G).
target_sources(trusmesh_studio PRIVATE assist/detector_slice.cpp assist/snapping.cpp)
