add_library(protogal_ics STATIC evrard.cpp king.cpp models.cpp placement.cpp)
target_include_directories(protogal_ics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(protogal_ics PUBLIC protogal_core)

add_executable(protogal-ics main.cpp)
target_link_libraries(protogal-ics PRIVATE protogal_ics)
