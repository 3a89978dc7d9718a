# The domain, in rooms (docs/architecture.md, "core/ in rooms"). No Qt, no
# ITK, no VTK. One static library per room; a room links only the rooms
# beneath it, and tests/check_layering.sh (ctest `layering`) fails on an
# include of any other room. Includes name the room: "core/geometry/volume.h".
# core/parallel.h (header-only) sits at core/ itself, for every room.
#
#   room       library              may use
#   study      trusmesh_study       synthetic, assist, session, geometry
#   synthetic  trusmesh_synthetic   session, geometry
#   assist     trusmesh_assist      session, geometry
#   tools      trusmesh_tools       session, geometry
#   session    trusmesh_session     geometry
#   geometry   trusmesh_geometry    vspring (CGAL for exact predicates, private)
#
# Keep this table, the ALLOWED table of tests/check_layering.sh and the one
# in docs/architecture.md the same.
find_package(CGAL REQUIRED)

# Plane and volume geometry: volume, voxel grid, world frame, planes and the
# sampling of a volume on them, mesh slicing, surface distances, the mesh
# check, voxelisation.
add_library(trusmesh_geometry STATIC
  geometry/volume.cpp
  geometry/slice_plane.cpp
  geometry/plane_sampling.cpp
  geometry/mesh_slicer.cpp
  geometry/surface_distance.cpp
  geometry/mesh_check.cpp
  geometry/voxelize.cpp
)
target_include_directories(trusmesh_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trusmesh_geometry PUBLIC vspring PRIVATE CGAL::CGAL)

# The session as plain data (contours, where they came from, display, fit
# settings), the contour list's queries, the undo history, small text helpers.
add_library(trusmesh_session STATIC
  session/session.cpp
  session/contour_list.cpp
)
target_link_libraries(trusmesh_session PUBLIC trusmesh_geometry)

# The studio's tools and view state without Qt: drawing, navigation,
# window/level, the 2D slice view's camera, the tool of a mode and button.
add_library(trusmesh_tools STATIC
  tools/slice_view.cpp
  tools/window_level.cpp
  tools/drawing_tool.cpp
  tools/navigation_tool.cpp
  tools/studio_tool.cpp
)
target_link_libraries(trusmesh_tools PUBLIC trusmesh_session)

# Assisted contouring (issue 12): the speckle filters' names, the boundary
# detector and its beam model, snapping a stroke, guidance (the next plane),
# the assist loop (fit, next plane, propose, accept, refit; `trusmesh assist`).
add_library(trusmesh_assist STATIC
  assist/speckle_filter.cpp
  assist/guidance.cpp
  assist/boundary_detector.cpp
  assist/contour_snap.cpp
  assist/assist.cpp
)
target_link_libraries(trusmesh_assist PUBLIC trusmesh_session)

# Synthetic data: the TRUS phantom (its parts, then the whole) and the
# analytic shapes and contour sampling that the studies and tests use.
add_library(trusmesh_synthetic STATIC
  synthetic/shapes.cpp
  synthetic/phantom_options.cpp
  synthetic/phantom_shape.cpp
  synthetic/phantom_scene.cpp
  synthetic/phantom_image.cpp
  synthetic/phantom_session.cpp
  synthetic/phantom_metadata.cpp
  synthetic/phantom.cpp
  synthetic/phantom_visibility.cpp
)
target_link_libraries(trusmesh_synthetic PUBLIC trusmesh_session)

# The validation study: scores (evaluate, the assist loop's against a phantom
# truth), the RBF and Laplacian baselines, study tables and the runner,
# shape-model training.
add_library(trusmesh_study STATIC
  study/evaluate.cpp
  study/assist_score.cpp
  study/rbf_surface.cpp
  study/study.cpp
  study/study_runner.cpp
  study/shape_training.cpp
)
target_link_libraries(trusmesh_study PUBLIC trusmesh_synthetic trusmesh_assist)

# All of core, for io/, app/, tests and benchmarks.
add_library(trusmesh_core INTERFACE)
target_link_libraries(trusmesh_core INTERFACE trusmesh_study trusmesh_tools)
