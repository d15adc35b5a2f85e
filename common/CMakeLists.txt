# What both solvers truly share: errors, case reading, HDF5/XDMF writing, command line.
add_library(hf_common src/schema.cpp src/case_file.cpp src/h5_file.cpp src/xdmf.cpp src/command_line.cpp src/h5_read.cpp src/output_schema.cpp)
target_include_directories(hf_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hf_common PUBLIC toml11::toml11 PRIVATE hdf5::hdf5)

execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE HF_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT HF_GIT_HASH)
  set(HF_GIT_HASH "unknown")
endif()
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/hf/version.hpp @ONLY)
target_include_directories(hf_common PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
