cmake_minimum_required(VERSION 3.20)
project(protogal VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PROTOGAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PROTOGAL_NATIVE "Optimise for the build machine's CPU (-march=native)" ON)
option(PROTOGAL_OPENMP "Use OpenMP" ON)
option(PROTOGAL_TESTS "Build the test suite" ON)
option(PROTOGAL_BENCH "Build the benchmarks" ON)
option(PROTOGAL_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; ASan + UBSan)" OFF)
option(PROTOGAL_MPI "Build with MPI when it is installed (OpenMPI from Debian; OFF: one process only)" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers)
# sqrt without errno lets the force kernels vectorise; nothing in protogal reads errno after math calls.
add_compile_options(-fno-math-errno)
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O3)
endif()
if(PROTOGAL_NATIVE AND NOT PROTOGAL_SANITIZE AND NOT PROTOGAL_FUZZ)
  add_compile_options(-march=native)
endif()
if(PROTOGAL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(PROTOGAL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PROTOGAL_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(GSL REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(CFITSIO REQUIRED IMPORTED_TARGET cfitsio)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
if(PROTOGAL_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
endif()
if(PROTOGAL_MPI AND NOT PROTOGAL_FUZZ)
  find_package(MPI COMPONENTS CXX)
  # TreePM's mesh on several processes is FFTW's MPI transforms of slabs.
  find_library(FFTW3_MPI_LIBRARY fftw3_mpi)
  find_path(FFTW3_MPI_INCLUDE_DIR fftw3-mpi.h)
  if(NOT MPI_CXX_FOUND)
    message(STATUS "MPI not found: a single-process build (scripts/install-deps.sh installs OpenMPI)")
    set(PROTOGAL_MPI OFF)
  elseif(NOT FFTW3_MPI_LIBRARY OR NOT FFTW3_MPI_INCLUDE_DIR)
    message(STATUS "FFTW's MPI library not found: a single-process build (scripts/install-deps.sh installs libfftw3-mpi-dev)")
    set(PROTOGAL_MPI OFF)
  endif()
else()
  set(PROTOGAL_MPI OFF)
endif()

# Provenance: the git commit and date are refreshed at every build, not only at configure.
add_custom_target(protogal_version ALL
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/protogal_version.hpp
          -DVERSION=${PROJECT_VERSION} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
          -DSANITIZE=${PROTOGAL_SANITIZE} -DOPENMP=${PROTOGAL_OPENMP}
          -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/protogal_version.hpp)

add_subdirectory(core)
add_subdirectory(physics)
add_subdirectory(sim)
add_subdirectory(ics)
add_subdirectory(analysis)

# cmake --install build --prefix P: the tools in P/bin, the tables they find by name in
# P/share/protogal/data (data_files.hpp) and the pipelines in P/share/protogal/pipelines,
# whose Makefiles find P/bin from there (pipelines/common/config.mk).
include(GNUInstallDirs)
install(TARGETS protogal-ics protogal-sim protogal-energy protogal-profile protogal-sampling protogal-rotcurve
                protogal-hotgas protogal-fof protogal-map protogal-power protogal-massfunction
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/protogal/data)
install(DIRECTORY pipelines/ DESTINATION ${CMAKE_INSTALL_DATADIR}/protogal/pipelines
        PATTERN "out*" EXCLUDE PATTERN "__pycache__" EXCLUDE)

if(PROTOGAL_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PROTOGAL_BENCH)
  add_subdirectory(bench)
endif()
if(PROTOGAL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
