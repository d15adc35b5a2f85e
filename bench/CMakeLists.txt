# Benchmarks print one JSON object per line; they check nothing, tests do.
foreach(b protocol lbm dem)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${b}/CMakeLists.txt)
    add_subdirectory(${b})
  endif()
endforeach()
