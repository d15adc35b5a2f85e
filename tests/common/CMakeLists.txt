hf_add_gtest(common_case_file_test case_file_test.cpp LIBS hf_common)
hf_add_gtest(common_output_test output_test.cpp LIBS hf_common hdf5::hdf5)
hf_add_gtest(common_command_line_test command_line_test.cpp LIBS hf_common)
hf_add_gtest(common_utf8_test utf8_test.cpp LIBS hf_common)
