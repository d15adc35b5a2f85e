# What both solvers truly share: errors, case reading, HDF5/XDMF writing, command line, log.
add_library(hf_common INTERFACE)
target_include_directories(hf_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
