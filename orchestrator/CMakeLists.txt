# The orchestrator: launches and watches both solvers and drives the coupled loop.
add_library(hf_orchestrator src/subcycling.cpp src/coupling_config.cpp src/solver_process.cpp
            src/progress.cpp src/run_summary.cpp src/coupled_run.cpp src/console.cpp
            src/placement.cpp src/core_claim.cpp src/core_load.cpp)
target_include_directories(hf_orchestrator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hf_orchestrator PUBLIC hf_protocol hf_common Threads::Threads)

add_executable(orchestrator src/main.cpp)
target_link_libraries(orchestrator PRIVATE hf_orchestrator)
