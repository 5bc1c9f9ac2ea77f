add_library(protogal_sim STATIC
  cooling/cooling.cpp gravity/gravity.cpp gravity/pm.cpp hydro/sph.cpp merging/merging.cpp timestep/timestep.cpp
  checkpoint.cpp domains.cpp gas_halo.cpp progress.cpp run_output.cpp setup.cpp simulation.cpp statistics.cpp timeline.cpp)
target_include_directories(protogal_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(protogal_sim PUBLIC protogal_physics)

add_executable(protogal-sim main.cpp)
target_link_libraries(protogal-sim PRIVATE protogal_sim)

# The force kernels: reciprocal square roots by hardware estimate plus a Newton step,
# and reassociated SIMD sums. Results stay deterministic (fixed by the compiled code);
# single-precision accuracy (~1e-7) is far below the tree's own force errors.
set_source_files_properties(gravity/gravity.cpp PROPERTIES COMPILE_OPTIONS "-ffast-math")
