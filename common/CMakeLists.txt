# What both solvers truly share: errors, case reading, HDF5/XDMF writing, command line.
add_library(hf_common src/schema.cpp src/case_file.cpp src/h5_file.cpp src/xdmf.cpp src/command_line.cpp src/h5_read.cpp src/output_schema.cpp src/interrupt.cpp src/memory_limit.cpp src/endpoint_syntax.cpp src/replace_file.cpp src/series_csv.cpp)
target_include_directories(hf_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hf_common PUBLIC toml11::toml11 PRIVATE hdf5::hdf5)

set(HF_VERSION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/hf/version.hpp)
add_custom_target(hf_version ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -DOUT=${HF_VERSION_HEADER}
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/write_version.cmake
  BYPRODUCTS ${HF_VERSION_HEADER}
  COMMENT "version header")
add_dependencies(hf_common hf_version)
target_include_directories(hf_common PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
