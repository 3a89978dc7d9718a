# The fitting library: depends on Eigen only.
add_library(vspring
  mesh.cpp
  template.cpp
  deform.cpp
  problem.cpp
  robust.cpp
  energy.cpp
  solve_level.cpp
  prior_term.cpp
  judge.cpp
  closest_point.cpp
  conflicts.cpp
  subdivision.cpp
  validate.cpp
  shape_model.cpp
)
target_include_directories(vspring PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vspring PUBLIC Eigen3::Eigen)
