add_library(protogal_core STATIC
  atomic_file.cpp cli.cpp cosmology.cpp csv.cpp data_files.cpp hdf5_util.cpp log.cpp octree.cpp params.cpp particles.cpp
  domain.cpp processes.cpp
  snapshot.cpp snapshot_binary.cpp snapshot_hdf5.cpp snapshot_write.cpp units.cpp)
add_dependencies(protogal_core protogal_version)
# Where data/ lies in the source tree: the last place a table name is looked up (data_files.hpp).
target_compile_definitions(protogal_core PRIVATE PROTOGAL_SOURCE_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
target_include_directories(protogal_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated
  ${CLI11_INCLUDE_DIR})
target_include_directories(protogal_core SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(protogal_core PUBLIC Eigen3::Eigen yaml-cpp ${HDF5_C_LIBRARIES} GSL::gsl)
if(PROTOGAL_OPENMP)
  target_link_libraries(protogal_core PUBLIC OpenMP::OpenMP_CXX)
endif()
# MPI (issue 15): entered only when a launcher started the process (processes.hpp).
if(PROTOGAL_MPI)
  target_link_libraries(protogal_core PUBLIC MPI::MPI_CXX)
  target_compile_definitions(protogal_core PRIVATE PROTOGAL_HAVE_MPI=1)
endif()
