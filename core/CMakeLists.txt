# The domain: sessions, shapes, metrics. No Qt. CGAL for exact predicates.
find_package(CGAL REQUIRED)
add_library(trusmesh_core
  session.cpp
  speckle_filter.cpp
  voxelize.cpp
  volume.cpp
  guidance.cpp
  mesh_check.cpp
  surface_distance.cpp
  shapes.cpp
  mesh_slicer.cpp
  shape_training.cpp
  # validation study: scores, the RBF baseline's solve, study tables
  evaluate.cpp
  rbf_surface.cpp
  study.cpp
  study_runner.cpp
  # the TRUS phantom: its parts, then the whole
  phantom_options.cpp
  phantom_shape.cpp
  phantom_scene.cpp
  phantom_image.cpp
  phantom_session.cpp
  phantom_metadata.cpp
  phantom.cpp
  phantom_visibility.cpp
  # the studio's Qt-free models (plane, 2D camera, tools, contour list)
  slice_plane.cpp
  slice_view.cpp
  plane_sampling.cpp
  window_level.cpp
  drawing_tool.cpp
  navigation_tool.cpp
  studio_tool.cpp
  contour_list.cpp
)
target_include_directories(trusmesh_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trusmesh_core PUBLIC vspring PRIVATE CGAL::CGAL)
# issue 12: the assisted-contouring boundary detector (no ITK; io/speckle.h filters its input)
target_sources(trusmesh_core PRIVATE boundary_detector.cpp)
# issue 12: the assisted-contouring loop (fit, next plane, propose, accept, refit; `trusmesh assist`)
target_sources(trusmesh_core PRIVATE assist.cpp)
# the assist loop scored against a phantom truth (`trusmesh assist --report`)
target_sources(trusmesh_core PRIVATE assist_score.cpp)
# issue 12: snapping a stroke onto the detected boundary (docs/assist.md, "Snapping")
target_sources(trusmesh_core PRIVATE contour_snap.cpp)
