# The command line (and, later, the studio). The only folder that may know Qt.
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
find_package(nlohmann_json REQUIRED)
add_executable(trusmesh
  cli/main.cpp
  cli/cmd_fit.cpp
  cli/cmd_check.cpp
  cli/cmd_demo.cpp
  cli/cmd_convert.cpp
  cli/cmd_phantom.cpp
  cli/cmd_sample.cpp
  cli/cmd_eval.cpp
  cli/cmd_study.cpp
  cli/cmd_info.cpp
  cli/cmd_prior.cpp
  cli/cmd_assist.cpp
  cli/truth.cpp
  cli/validators.cpp
)
target_include_directories(trusmesh PRIVATE ${CLI11_INCLUDE_DIR})
target_compile_definitions(trusmesh PRIVATE TRUSMESH_VERSION="${PROJECT_VERSION}")
target_link_libraries(trusmesh PRIVATE trusmesh_io trusmesh_core vspring nlohmann_json::nlohmann_json)
# Debian's CLI11 (2.1) is header-only (its precompiled mode came in 2.2) and
# costs each file that includes it 5 s of compiling at -O3 and 11 s under
# ASan; precompiled once per build, it saves about 70 s (Release) and 150 s
# (ASan) of CPU on 2 cores (docs/formats.md, "Time").
target_precompile_headers(trusmesh PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp>)

# The studio's Qt-free models (app/studio/model/), built with or without the studio.
add_subdirectory(studio/model)
# The studio (Qt5 + VTK's Qt module), app/studio/; -DTRUSMESH_BUILD_STUDIO=OFF skips it.
if(TRUSMESH_BUILD_STUDIO)
  add_subdirectory(studio)
endif()

# The prior's pictures (issue 11; app/cli/prior_pictures.cpp): the modes and
# the validation plot, rendered with VTK offscreen (vtkXYPlotActor: ChartsCore
# would need MPI's C target at configure time).
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel FiltersCore RenderingCore RenderingOpenGL2
  RenderingFreeType RenderingAnnotation IOImage)
target_sources(trusmesh PRIVATE cli/prior_pictures.cpp)
target_link_libraries(trusmesh PRIVATE ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS trusmesh MODULES ${VTK_LIBRARIES})
