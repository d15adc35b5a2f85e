# The lbm_solver executable: case reading, output, standalone runs and the coupled participant.
add_library(hf_lbm_app lbm_case.cpp lbm_output.cpp lbm_run.cpp)
target_include_directories(hf_lbm_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hf_lbm_app PUBLIC hf_lbm hf_common hf_protocol)

add_executable(lbm_solver main.cpp)
target_link_libraries(lbm_solver PRIVATE hf_lbm_app)
