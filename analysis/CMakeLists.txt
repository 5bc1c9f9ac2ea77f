add_library(protogal_analysis STATIC energy.cpp fof.cpp fof_catalogue.cpp galaxy.cpp map.cpp map_fits.cpp massfunction.cpp
  power.cpp profile.cpp)
target_include_directories(protogal_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# SPH re-analysis uses the simulator's own density solver (physics/): one implementation.
target_link_libraries(protogal_analysis PUBLIC protogal_physics)

foreach(tool energy profile sampling rotcurve hotgas fof map power massfunction)
  add_executable(protogal-${tool} ${tool}_main.cpp)
  target_link_libraries(protogal-${tool} PRIVATE protogal_analysis)
endforeach()

# The maps are FITS files.
target_link_libraries(protogal_analysis PRIVATE PkgConfig::CFITSIO)
