add_executable(lbm_bench lbm_bench.cpp)
target_link_libraries(lbm_bench PRIVATE hf_lbm OpenMP::OpenMP_CXX)
target_compile_options(lbm_bench PRIVATE -O3)
