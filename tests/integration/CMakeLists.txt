# Several processes together: the orchestrator against scripted participants (faults, counts).
add_test(NAME orchestrator_scripted_participants
         COMMAND ${HYDROFRAC_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_orchestrator.py $<TARGET_FILE:orchestrator>)
set_tests_properties(orchestrator_scripted_participants PROPERTIES TIMEOUT 300)
