# Fuzz targets for the file readers. Each target's LLVMFuzzerTestOneInput is
# built twice: here with fuzz_driver.cpp as its main (any compiler; ctest
# runs it on seeds from the shared bags and mutants of them: the CI smoke),
# and by bench/fuzz/run.sh with clang-15 and libFuzzer, ASan and UBSan for
# real campaigns.
foreach(target cdr bag_file map_file cloud_file mesh_file run_folder config_file)
  add_executable(fuzz_${target} fuzz_${target}.cpp fuzz_driver.cpp)
  target_link_libraries(fuzz_${target} PRIVATE incline::eval incline::octomap
                        $<BUILD_INTERFACE:incline_warnings>)
  string(TOUPPER ${target} upper)
  target_compile_definitions(fuzz_${target} PRIVATE INCLINE_FUZZ_${upper})
endforeach()
get_filename_component(fuzz_data "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
set(fuzz_bags ${fuzz_data}/bags)
add_test(NAME fuzz.cdr_smoke COMMAND fuzz_cdr --seeds-from ${fuzz_bags} --mutations 300)
add_test(NAME fuzz.bag_file_smoke COMMAND fuzz_bag_file --seeds-from ${fuzz_bags} --mutations 60)
add_test(NAME fuzz.map_file_smoke COMMAND fuzz_map_file --seeds-from ${fuzz_data} --mutations 30)
add_test(NAME fuzz.cloud_file_smoke COMMAND fuzz_cloud_file --seeds-from ${fuzz_data} --mutations 40)
add_test(NAME fuzz.mesh_file_smoke COMMAND fuzz_mesh_file --seeds-from ${fuzz_data} --mutations 200)
# Seeded in code (a simulated run's files; the presets and a map's YAML):
# they run without the shared data.
add_test(NAME fuzz.run_folder_smoke COMMAND fuzz_run_folder --seeds-from . --mutations 60)
add_test(NAME fuzz.config_file_smoke COMMAND fuzz_config_file --seeds-from . --mutations 300)
set_tests_properties(fuzz.cdr_smoke fuzz.bag_file_smoke fuzz.map_file_smoke fuzz.cloud_file_smoke
                     fuzz.mesh_file_smoke fuzz.run_folder_smoke fuzz.config_file_smoke PROPERTIES
                     SKIP_RETURN_CODE 77 TIMEOUT 600)
