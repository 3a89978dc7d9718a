# The domain: sessions, shapes, metrics. No Qt. CGAL for exact predicates.
find_package(CGAL REQUIRED)
add_library(trusmesh_core
  session.cpp
  voxelize.cpp
  volume.cpp
  guidance.cpp
  mesh_check.cpp
  surface_distance.cpp
  shapes.cpp
)
target_include_directories(trusmesh_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trusmesh_core PUBLIC vspring PRIVATE CGAL::CGAL)
