add_executable(protocol_bench protocol_bench.cpp)
target_link_libraries(protocol_bench PRIVATE hf_protocol Threads::Threads)
