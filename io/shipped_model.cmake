# trusmesh_shipped_model_source(OUT): generates OUT (a C++ source in the
# current binary folder) that compiles in the shipped shape model
# data/models/prostate-msd16.json (`trusmesh prior build`), via
# io/embed_text.cmake, regenerated when the model changes. Used by io/ and
# by the fuzz build, which compiles io's sources itself.
function(trusmesh_shipped_model_source out)
  set(model ${PROJECT_SOURCE_DIR}/data/models/prostate-msd16.json)
  set(dep)
  if(EXISTS ${model})
    set(dep ${model})
  endif()
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DIN=${model} -DOUT=${out} -DNAME=kShippedShapeModelJson
            -P ${PROJECT_SOURCE_DIR}/io/embed_text.cmake
    DEPENDS ${PROJECT_SOURCE_DIR}/io/embed_text.cmake ${dep}
    COMMENT "Embedding the shipped shape model"
    VERBATIM)
endfunction()
