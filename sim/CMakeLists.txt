add_library(protogal_sim STATIC
  gravity/gravity.cpp timestep/timestep.cpp statistics.cpp simulation.cpp checkpoint.cpp)
target_include_directories(protogal_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(protogal_sim PUBLIC protogal_core)

add_executable(protogal-sim main.cpp)
target_link_libraries(protogal-sim PRIVATE protogal_sim)
