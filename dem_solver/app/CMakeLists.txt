# The dem_solver executable: case reading, output, standalone runs and the coupled participant.
add_library(hf_dem_app dem_case.cpp dem_output.cpp dem_run.cpp particles_file.cpp pack_command.cpp)
target_include_directories(hf_dem_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hf_dem_app PUBLIC hf_dem hf_common hf_protocol)

add_executable(dem_solver main.cpp)
target_link_libraries(dem_solver PRIVATE hf_dem_app)
