add_executable(lbm_bench lbm_bench.cpp)
target_link_libraries(lbm_bench PRIVATE hf_lbm OpenMP::OpenMP_CXX)
target_compile_options(lbm_bench PRIVATE -O3)
target_include_directories(lbm_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
