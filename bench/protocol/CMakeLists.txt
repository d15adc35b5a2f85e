add_executable(protocol_bench protocol_bench.cpp)
target_link_libraries(protocol_bench PRIVATE hf_protocol Threads::Threads)
target_include_directories(protocol_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
