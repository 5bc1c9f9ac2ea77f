find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests and short physics regressions, one file per module.
set(PROTOGAL_TEST_SOURCES
  test_params.cpp test_snapshot.cpp test_octree_gravity.cpp test_king.cpp test_timestep.cpp
  test_integrator.cpp test_energy_analysis.cpp test_sph.cpp
  test_evrard.cpp test_profile.cpp test_shocktube.cpp test_cooling.cpp
  test_rotating.cpp test_merging.cpp test_data_files.cpp test_galaxy.cpp test_cosmology.cpp test_comoving.cpp test_fof.cpp test_map.cpp
  test_box.cpp test_treepm.cpp test_massfunction.cpp)
add_executable(protogal_tests ${PROTOGAL_TEST_SOURCES})
target_link_libraries(protogal_tests PRIVATE protogal_sim protogal_ics protogal_analysis GTest::gtest_main)
target_compile_definitions(protogal_tests PRIVATE PROTOGAL_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
gtest_discover_tests(protogal_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The shipped tables are the published files (data/README.md gives the checksums).
add_test(NAME data_checksums COMMAND sh -c "cd sd93 && sha1sum -c --quiet cooling.sha1sum && cd ../evrard && sha1sum -c --quiet reference.sha1sum"
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/data)

# The layering: core <- physics <- {ics, sim, analysis}, and no sim/ module includes another.
add_test(NAME layering COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py ${CMAKE_SOURCE_DIR})

add_test(NAME cli_help COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_help.sh ${CMAKE_BINARY_DIR}/bin)
add_test(NAME huge_pages COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/huge_pages.sh ${CMAKE_BINARY_DIR}/bin)

add_test(NAME cli_bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(cli_bad_input PROPERTIES TIMEOUT 300)

# Client test: yt (Debian's python3-yt) opens a protogal snapshot.
add_test(NAME client_yt COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/client_yt.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(client_yt PROPERTIES TIMEOUT 300)

add_test(NAME params_doc COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/params_doc.sh ${CMAKE_BINARY_DIR}/bin)

# Client test: yt opens the cosmological initial conditions (flat LCDM and the standard-CDM workaround).
add_test(NAME client_yt_ics COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/client_yt_ics.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(client_yt_ics PROPERTIES TIMEOUT 300)
add_test(NAME box_run COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/box_run.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(box_run PROPERTIES TIMEOUT 300)
add_test(NAME foreign_catalogue COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/foreign_catalogue.sh ${CMAKE_BINARY_DIR}/bin)
if(PROTOGAL_MPI)
  add_test(NAME mpi_processes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_processes.sh ${CMAKE_BINARY_DIR}/bin)
  # The collectives, the domain decomposition and tree gravity on 1, 2, 3 and 4 processes.
  add_executable(protogal_mpi_tests test_processes.cpp test_gravity_processes.cpp)
  target_link_libraries(protogal_mpi_tests PRIVATE protogal_sim protogal_ics GTest::gtest)
  add_test(NAME mpi_unit COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_unit.sh $<TARGET_FILE:protogal_mpi_tests>)
  # protogal-sim on 1, 2 and 4 processes: a King model, restarts across process counts.
  add_test(NAME mpi_sim COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_sim.sh ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(mpi_sim PROPERTIES TIMEOUT 300)
  # SPH on 1, 2 and 4 processes: a blast to rounding, the Evrard collapse, restarts.
  add_test(NAME mpi_gas COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_gas.sh ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(mpi_gas PROPERTIES TIMEOUT 600)
  # A CDM sphere with cooling and merging on 1, 2 and 4 processes: the galaxy's mass, restarts.
  add_test(NAME mpi_galaxy COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_galaxy.sh ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(mpi_galaxy PROPERTIES TIMEOUT 600)
  # A periodic gas box (TreePM) on 1, 2 and 4 processes.
  add_test(NAME mpi_cosmo COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_cosmo.sh ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(mpi_cosmo PROPERTIES TIMEOUT 600)
  # protogal-fof on 1, 2 and 4 processes: identical catalogues, the groups of brute force.
  add_test(NAME mpi_fof COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_fof.sh ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(mpi_fof PROPERTIES TIMEOUT 300)
  # The galaxy pipeline's chain through make with MPIRUN: the simulator and FoF on 2 processes.
  add_test(NAME pipeline_galaxy_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_galaxy.sh ${CMAKE_BINARY_DIR}/bin 2)
  set_tests_properties(pipeline_galaxy_mpi PROPERTIES TIMEOUT 900)
  # Processes that meet at every step wait a time slice at each meeting when another test
  # holds a core: the galaxy's 2-process run took 8 s alone and 50 s beside two busy loops
  # (its 4-process run 13 and 141 s). So the MPI tests take both of CI's cores.
  set_tests_properties(mpi_processes mpi_unit mpi_sim mpi_gas mpi_galaxy mpi_cosmo mpi_fof pipeline_galaxy_mpi PROPERTIES PROCESSORS 2)
endif()
add_test(NAME box_gas COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/box_gas.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(box_gas PROPERTIES TIMEOUT 300)
add_test(NAME box_growth COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/box_growth.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(box_growth PROPERTIES TIMEOUT 600)
add_test(NAME client_yt_box COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/client_yt_box.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(client_yt_box PROPERTIES TIMEOUT 300)

# Client test: yt opens a protogal-fof catalogue of a GADGET-2-style periodic snapshot.
add_test(NAME client_yt_fof COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/client_yt_fof.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(client_yt_fof PROPERTIES TIMEOUT 300)

# Client test: astropy reads a protogal-map FITS file and its WCS; the maps hold the frame's mass.
add_test(NAME client_astropy_map COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/client_astropy_map.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(client_astropy_map PROPERTIES TIMEOUT 300)

# The galaxy pipeline's CI-sized chain through make: products present, complete, consistent.
add_test(NAME pipeline_galaxy COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_galaxy.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(pipeline_galaxy PROPERTIES TIMEOUT 900)

# The other pipelines' CI-sized chains through make, with their products and physics checked.
foreach(pipeline king evrard rotating box)
  add_test(NAME pipeline_${pipeline} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_tiny.sh ${CMAKE_BINARY_DIR}/bin ${pipeline})
  set_tests_properties(pipeline_${pipeline} PROPERTIES TIMEOUT 600)
endforeach()

# The installed tree works on its own: tools, tables by name, the Evrard pipeline.
add_test(NAME install_tree COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_tree.sh ${CMAKE_BINARY_DIR})
set_tests_properties(install_tree PROPERTIES TIMEOUT 600)

# Every fuzz target briefly, on its seed corpus and the inputs of the crashes it found
# (tests/fuzz/run.sh: a clang build of its own with libFuzzer, ASan and UBSan).
find_program(PROTOGAL_CLANGXX clang++)
if(PROTOGAL_CLANGXX)
  add_test(NAME fuzz_short COMMAND bash ${CMAKE_SOURCE_DIR}/tests/fuzz/run.sh 10 ${CMAKE_BINARY_DIR}/fuzz-build)
  set_tests_properties(fuzz_short PROPERTIES TIMEOUT 1500 ENVIRONMENT FUZZ_SEED=1)
endif()

# kill -9 at random instants of an Evrard run, resumed each time: complete files, a bit-identical end.
foreach(case evrard galaxy)
  add_test(NAME torture_kill9_${case} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/torture/kill9.sh ${CMAKE_BINARY_DIR}/bin 6 1 ${case})
  set_tests_properties(torture_kill9_${case} PROPERTIES TIMEOUT 600)
endforeach()
add_test(NAME torture_full_disk COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/torture/full_disk.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(torture_full_disk PROPERTIES TIMEOUT 300)

# Every analysis tool on GADGET-4, GADGET-2 (single and multi-file), SWIFT and legacy binary snapshots.
add_test(NAME foreign_snapshots COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/foreign_snapshots.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(foreign_snapshots PROPERTIES TIMEOUT 300)
