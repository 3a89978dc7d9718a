# Files: sessions (JSON), meshes (VTK), images (ITK, later). No Qt.
find_package(nlohmann_json REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 of image files
# IOXMLParser, IOCore: the VTP guard parses with vtkXMLDataParser and decodes
# with vtkBase64Utilities and VTK's data compressors (io/mesh/vtp_guard.cpp).
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOCore IOGeometry IOPLY IOXML IOXMLParser FiltersCore FiltersGeneral)
# ITK for label maps (label_surface). Debian's ITKConfig loads every module it
# was built with, and ITKHDF5 does find_package(HDF5 COMPONENTS CXX C), which
# needs the C language enabled. Targets carry their include directories.
enable_language(C)
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONIFTI ITKIOMeta ITKIONRRD ITKIOGDCM ITKGDCM
             ITKSmoothing ITKImageGrid ITKImageFunction ITKTransform)
add_library(trusmesh_itk INTERFACE)  # also for tests that write images
target_include_directories(trusmesh_itk INTERFACE ${ITK_INCLUDE_DIRS})
target_link_libraries(trusmesh_itk INTERFACE ${ITK_LIBRARIES})
# ITK headers bundle Eigen 3.3 (itkeigen/); make them use the project's Eigen so
# that one translation unit never mixes two Eigen versions.
target_compile_definitions(trusmesh_itk INTERFACE ITK_USE_SYSTEM_EIGEN)
target_link_libraries(trusmesh_itk INTERFACE Eigen3::Eigen)
add_library(trusmesh_io
  atomic_file.cpp
  dicom_series.cpp
  image_header_check.cpp
  image_io.cpp
  label_surface.cpp
  iso_surface.cpp
  json_util.cpp
  fit_report.cpp
  markups_json.cpp
  mesh_io.cpp
  mesh/common.cpp
  mesh/obj.cpp
  mesh/ply.cpp
  mesh/stl.cpp
  mesh/vtk_session.cpp
  mesh/vtp.cpp
  mesh/vtp_guard.cpp
  phantom_metadata_json.cpp
  session_image.cpp
  session_json.cpp
  shape_model_io.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/shipped_shape_model.cpp
)
target_include_directories(trusmesh_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trusmesh_io PUBLIC trusmesh_core PRIVATE nlohmann_json::nlohmann_json OpenSSL::Crypto ${VTK_LIBRARIES} trusmesh_itk)
# image_io: zlib to check that a .nii.gz holds all its data (ITK's NIfTI
# reader silently zero-fills a cut one).
find_package(ZLIB REQUIRED)
target_link_libraries(trusmesh_io PRIVATE ZLIB::ZLIB)

# The shipped shape model (data/models/, `trusmesh prior build`), compiled in
# so that `trusmesh fit` and the studio find it wherever they run.
include(${CMAKE_CURRENT_SOURCE_DIR}/shipped_model.cmake)
trusmesh_shipped_model_source(${CMAKE_CURRENT_BINARY_DIR}/shipped_shape_model.cpp)

# issue 12: speckle reduction of a 2D slice (ITK median, curvature flow,
# gradient anisotropic diffusion; header-only ITK modules).
target_sources(trusmesh_io PRIVATE speckle.cpp)
