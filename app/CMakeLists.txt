# The command line (and, later, the studio). The only folder that may know Qt.
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
find_package(nlohmann_json REQUIRED)
add_executable(trusmesh
  cli/main.cpp
  cli/cmd_fit.cpp
  cli/cmd_check.cpp
  cli/cmd_demo.cpp
)
target_include_directories(trusmesh PRIVATE ${CLI11_INCLUDE_DIR})
target_compile_definitions(trusmesh PRIVATE TRUSMESH_VERSION="${PROJECT_VERSION}")
target_link_libraries(trusmesh PRIVATE trusmesh_io trusmesh_core vspring nlohmann_json::nlohmann_json)
