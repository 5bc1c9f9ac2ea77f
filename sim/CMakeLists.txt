add_library(protogal_sim STATIC
  cooling/cooling.cpp hydro/sph.cpp merging/merging.cpp timestep/timestep.cpp
  checkpoint.cpp domains.cpp gas_halo.cpp progress.cpp run_output.cpp setup.cpp simulation.cpp statistics.cpp timeline.cpp)
target_include_directories(protogal_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(protogal_sim PUBLIC protogal_physics)

add_executable(protogal-sim main.cpp)
target_link_libraries(protogal-sim PRIVATE protogal_sim)

