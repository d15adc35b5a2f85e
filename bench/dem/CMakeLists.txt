# dem_bench: DEM speed in particle-steps per second, one JSON object per line.
add_executable(dem_bench dem_bench.cpp)
target_link_libraries(dem_bench PRIVATE hf_dem)
