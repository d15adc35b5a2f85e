# The coupling protocol: PROTOCOL.md is the spec, this library and python/ implement it.
add_library(hf_protocol src/message.cpp src/codec.cpp src/endpoint.cpp src/typed.cpp src/frame_pool.cpp src/participant.cpp
            src/kinematics_filter.cpp)
target_include_directories(hf_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hf_protocol PUBLIC hf_common cppzmq)
