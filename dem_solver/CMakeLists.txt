# dem_solver: the discrete element library (hf_dem); the executable lives in app/.
add_library(hf_dem
  src/bonds.cpp
  src/contact_law.cpp
  src/critical_step.cpp
  src/integrator.cpp
  src/neighbor_grid.cpp
  src/packing.cpp
  src/particles.cpp
  src/simulation.cpp
  src/walls.cpp)
target_include_directories(hf_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hf_dem PUBLIC hf_common)

add_subdirectory(app)
