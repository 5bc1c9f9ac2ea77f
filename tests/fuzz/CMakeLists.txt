# Fuzz targets (clang's libFuzzer, with ASan and UBSan): -DPROTOGAL_FUZZ=ON with clang.
# tests/fuzz/run.sh builds and runs them; corpus/ holds a seed of valid files per target.
foreach(target params snapshot_binary snapshot_hdf5 cooling_table transfer_table tables)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_params PRIVATE protogal_ics)
target_link_libraries(fuzz_snapshot_binary PRIVATE protogal_core)
target_link_libraries(fuzz_snapshot_hdf5 PRIVATE protogal_core)
target_link_libraries(fuzz_cooling_table PRIVATE protogal_physics)
target_link_libraries(fuzz_transfer_table PRIVATE protogal_ics)
target_link_libraries(fuzz_tables PRIVATE protogal_analysis)
