# Physics that several stages share, below all of them: core <- physics <- {ics, sim, analysis}.
add_library(protogal_physics STATIC cooling_table.cpp gravity.cpp gravity_direct.cpp mesh.cpp pm.cpp power_spectrum.cpp
  spectrum_params.cpp sph_density.cpp)
target_include_directories(protogal_physics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(protogal_physics PUBLIC protogal_core PkgConfig::FFTW3)
if(PROTOGAL_MPI)  # the mesh of TreePM in slabs over the processes (pm.cpp)
  target_include_directories(protogal_physics PRIVATE ${FFTW3_MPI_INCLUDE_DIR})
  target_link_libraries(protogal_physics PUBLIC ${FFTW3_MPI_LIBRARY})
  target_compile_definitions(protogal_physics PRIVATE PROTOGAL_HAVE_MPI=1)
endif()
# The force kernels: reciprocal square roots by hardware estimate plus a Newton step,
# and reassociated SIMD sums. Results stay deterministic (fixed by the compiled code);
# single-precision accuracy (~1e-7) is far below the tree's own force errors. The direct
# sum is compiled alike.
set_source_files_properties(gravity.cpp gravity_direct.cpp PROPERTIES COMPILE_OPTIONS "-ffast-math")
