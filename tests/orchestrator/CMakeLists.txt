hf_add_gtest(orchestrator_tests placement_test.cpp core_claim_test.cpp core_load_test.cpp
             subcycling_test.cpp
             LIBS hf_orchestrator)
