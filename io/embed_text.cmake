# Writes OUT: a C++ source defining `const char* const trusmesh::io::NAME`
# holding the text of IN (empty if IN does not exist), as raw string
# literals in 30,000-character pieces.
#   cmake -DIN=file -DOUT=file.cpp -DNAME=kSymbol -P embed_text.cmake
if(EXISTS "${IN}")
  file(READ "${IN}" content)
else()
  set(content "")
endif()
string(LENGTH "${content}" n)
set(out "// Generated from ${IN} by io/embed_text.cmake at build time. Do not edit.\nnamespace trusmesh::io {\nextern const char* const ${NAME};\nconst char* const ${NAME} =\n")
if(n EQUAL 0)
  string(APPEND out "\"\"")
endif()
set(pos 0)
while(pos LESS n)
  string(SUBSTRING "${content}" ${pos} 30000 piece)
  string(APPEND out "R\"tmjs(${piece})tmjs\"\n")
  math(EXPR pos "${pos} + 30000")
endwhile()
string(APPEND out ";\n}  // namespace trusmesh::io\n")
file(WRITE "${OUT}.tmp" "${out}")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different "${OUT}.tmp" "${OUT}")
file(REMOVE "${OUT}.tmp")
