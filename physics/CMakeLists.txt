# Physics that several stages share, below all of them: core <- physics <- {ics, sim, analysis}.
add_library(protogal_physics STATIC cooling_table.cpp gravity_direct.cpp mesh.cpp power_spectrum.cpp spectrum_params.cpp
  sph_density.cpp)
target_include_directories(protogal_physics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(protogal_physics PUBLIC protogal_core PkgConfig::FFTW3)
# As the tree walk (sim/gravity): the same compiled arithmetic for the direct sum the
# initial conditions' spin is computed with.
set_source_files_properties(gravity_direct.cpp PROPERTIES COMPILE_OPTIONS "-ffast-math")
