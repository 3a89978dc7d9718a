# Files: sessions (JSON), meshes (VTK), images (ITK, later). No Qt.
find_package(nlohmann_json REQUIRED)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOGeometry IOPLY IOXML)
add_library(trusmesh_io
  atomic_file.cpp
)
target_include_directories(trusmesh_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trusmesh_io PUBLIC trusmesh_core PRIVATE nlohmann_json::nlohmann_json ${VTK_LIBRARIES})
