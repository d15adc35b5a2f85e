# LBM verification: each physics test states its reference and tolerance.
hf_add_gtest(lbm_channel_test channel_test.cpp LIBS hf_lbm)
hf_add_gtest(lbm_taylor_green_test taylor_green_test.cpp LIBS hf_lbm)
hf_add_gtest(lbm_injection_test injection_test.cpp LIBS hf_lbm)
hf_add_gtest(lbm_usage_test usage_test.cpp LIBS hf_lbm)
hf_add_gtest(lbm_moving_disc_test moving_disc_test.cpp LIBS hf_lbm)
hf_add_gtest(lbm_circular_couette_test circular_couette_test.cpp LIBS hf_lbm)
hf_add_gtest(lbm_cylinder_test cylinder_test.cpp LIBS hf_lbm LABELS slow)
hf_add_gtest(lbm_drag_test drag_test.cpp LIBS hf_lbm)
