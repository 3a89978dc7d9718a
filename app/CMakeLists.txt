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

# The studio's Qt-free models (app/studio/model/), built with or without the studio.
add_subdirectory(studio/model)
# The studio (Qt5 + VTK's Qt module), app/studio/; -DTRUSMESH_BUILD_STUDIO=OFF skips it.
if(TRUSMESH_BUILD_STUDIO)
  add_subdirectory(studio)
endif()
