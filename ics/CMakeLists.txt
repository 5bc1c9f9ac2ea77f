add_library(protogal_ics STATIC box.cpp cdm.cpp evrard.cpp king.cpp linear_field.cpp models.cpp placement.cpp
  rotating.cpp spin.cpp)
target_include_directories(protogal_ics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The spin of the spheres is measured with the direct summation of physics/, and for large
# spheres with its tree gravity.
target_link_libraries(protogal_ics PUBLIC protogal_physics PkgConfig::FFTW3)

add_executable(protogal-ics main.cpp)
target_link_libraries(protogal-ics PRIVATE protogal_ics)
