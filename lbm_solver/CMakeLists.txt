# The LBM library; the executable front-end lives in app/.
add_library(hf_lbm
  src/lattice.cpp
  src/geometry.cpp
  src/closed_pores.cpp
  src/curved_boundary.cpp
  src/side_boundaries.cpp
  src/stream_collide.cpp
  src/compact_steps.cpp
  src/injection.cpp
  src/health.cpp
  src/units.cpp)
target_include_directories(hf_lbm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hf_lbm PUBLIC hf_common PRIVATE OpenMP::OpenMP_CXX)
target_compile_options(hf_lbm PRIVATE -O3)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # Whole 512-bit vectors: the runs of the bulk pass are widened to them (rebuild_runs), and the
  # compact even steps are the compiler's loop over the same collision.
  set_source_files_properties(src/stream_collide.cpp src/compact_steps.cpp PROPERTIES
    COMPILE_OPTIONS "-mprefer-vector-width=512")
endif()

add_subdirectory(app)
