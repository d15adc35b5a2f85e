cmake_minimum_required(VERSION 3.18)
# C is enabled because Debian's FindHDF5 needs it.
project(hydrofrac VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_compile_options(-Wall -Wextra)

option(HYDROFRAC_NATIVE "Tune for the build machine (-march=native)" ON)
if(HYDROFRAC_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(cppzmq REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(GTest REQUIRED CONFIG)
find_package(toml11 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)

# The Python tests and tools use Debian's interpreter, which sees python3-zmq, -numpy, -h5py.
set(HYDROFRAC_PYTHON /usr/bin/python3 CACHE FILEPATH "Python interpreter with Debian's numpy, zmq, h5py")

enable_testing()

add_subdirectory(common)
add_subdirectory(coupler_protocol)
add_subdirectory(lbm_solver)
add_subdirectory(dem_solver)
add_subdirectory(orchestrator)
add_subdirectory(bench)
add_subdirectory(tests)
