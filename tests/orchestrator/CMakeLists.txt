# Orchestrator pieces that need no solver.
hf_add_gtest(orchestrator_kinematics_filter_test kinematics_filter_test.cpp LIBS hf_orchestrator)
