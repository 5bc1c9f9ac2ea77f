add_library(protogal_analysis STATIC energy.cpp)
target_include_directories(protogal_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(protogal_analysis PUBLIC protogal_core)

add_executable(protogal-energy energy_main.cpp)
target_link_libraries(protogal-energy PRIVATE protogal_analysis)
