hf_add_gtest(protocol_codec_test codec_test.cpp LIBS hf_protocol)
hf_add_gtest(protocol_endpoint_test endpoint_test.cpp LIBS hf_protocol)

add_executable(hfcp_peer hfcp_peer.cpp)
target_link_libraries(hfcp_peer PRIVATE hf_protocol)
set_target_properties(hfcp_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

set(pair ${CMAKE_CURRENT_SOURCE_DIR}/run_pair.py)
set(cpp_peer $<TARGET_FILE:hfcp_peer>)
set(py_peer ${HYDROFRAC_PYTHON} ${PROJECT_SOURCE_DIR}/coupler_protocol/python/tests/peer.py)
# Two processes, a whole handshake and a few windows at the reference scene's size.
add_test(NAME protocol_two_process_ipc COMMAND ${HYDROFRAC_PYTHON} ${pair} ipc 7317 5 -- ${cpp_peer} -- ${cpp_peer})
add_test(NAME protocol_two_process_tcp COMMAND ${HYDROFRAC_PYTHON} ${pair} tcp 7317 5 -- ${cpp_peer} -- ${cpp_peer})
# Interoperability, both ways, arrays bit for bit.
add_test(NAME protocol_interop_cpp_orchestrator_python_solver
         COMMAND ${HYDROFRAC_PYTHON} ${pair} tcp 7317 5 -- ${cpp_peer} -- ${py_peer})
add_test(NAME protocol_interop_python_orchestrator_cpp_solver
         COMMAND ${HYDROFRAC_PYTHON} ${pair} ipc 7317 5 -- ${py_peer} -- ${cpp_peer})
add_test(NAME protocol_python_unit
         COMMAND ${HYDROFRAC_PYTHON} -m unittest discover -s ${PROJECT_SOURCE_DIR}/coupler_protocol/python/tests -p "test_*.py")
hf_add_gtest(protocol_kinematics_filter_test kinematics_filter_test.cpp LIBS hf_protocol)
