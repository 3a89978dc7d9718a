# trusmesh_studio_model: the studio's Qt-free models (the document, the
# export jobs). No Qt: built even with -DTRUSMESH_BUILD_STUDIO=OFF, so its
# headless tests (document_test, export_jobs_test) also run in the
# sanitizer build; tests/check_layering.sh keeps Qt out of this folder.
add_library(trusmesh_studio_model STATIC document.cpp export_jobs.cpp)
target_compile_definitions(trusmesh_studio_model PRIVATE TRUSMESH_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
target_link_libraries(trusmesh_studio_model PUBLIC trusmesh_io trusmesh_core)
