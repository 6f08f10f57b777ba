# The incline CLI: exit codes, messages and JSON keys.
if(NOT TARGET incline)
  return()
endif()
find_package(Python3 COMPONENTS Interpreter)
set(cli $<TARGET_FILE:incline>)
set(out ${CMAKE_CURRENT_BINARY_DIR})

add_test(NAME cli.verify_builtin
  COMMAND ${cli} raycast verify --map builtin --particles 4 --json ${out}/verify.json)
add_test(NAME cli.bench_builtin
  COMMAND ${cli} raycast bench --map builtin --particles 2 --repeats 1 --sensor hokuyo-ut
          --json ${out}/bench.json)
add_test(NAME cli.bench_variants_builtin
  COMMAND ${cli} raycast bench --map builtin --particles 2 --repeats 1
          --backends embree,embree:lane-by-lane,embree:packet1 --json ${out}/bench_variants.json)
add_test(NAME cli.bench_bare_beam_major
  COMMAND ${cli} raycast bench --map builtin --particles 4 --repeats 1 --poses converged
          --order beam-major --backends embree,embree:bare --json ${out}/bench_bare.json)
add_test(NAME cli.bench_correction_builtin
  COMMAND ${cli} bench correction --map builtin --particles 5 --sensor hokuyo-ut --repeats 1
          --json ${out}/correction.json)
if(Python3_FOUND)
  add_test(NAME cli.bench_correction_json_keys
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py ${out}/correction.json
            particles readings speedup backends.embree.ms_per_correction
            backends.octomap.ms_per_correction)
  set_tests_properties(cli.bench_correction_json_keys PROPERTIES DEPENDS cli.bench_correction_builtin)
  add_test(NAME cli.bench_bare_json_keys
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py ${out}/bench_bare.json
            poses=converged order=beam-major bare_over_embree backends.embree:bare.rays_per_s)
  set_tests_properties(cli.bench_bare_json_keys PROPERTIES DEPENDS cli.bench_bare_beam_major)
  add_test(NAME cli.verify_json_keys
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py ${out}/verify.json
            rays same_hit_miss same_voxel range_diff_max_m disagreements)
  set_tests_properties(cli.verify_json_keys PROPERTIES DEPENDS cli.verify_builtin)
  add_test(NAME cli.bench_json_keys
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py ${out}/bench.json
            rays threads speedup backends.embree.rays_per_s backends.embree.build_s
            backends.embree.memory_mb backends.embree.primitives backends.octomap.rays_per_s)
  set_tests_properties(cli.bench_json_keys PROPERTIES DEPENDS cli.bench_builtin)
  add_test(NAME cli.bench_variants_json_keys
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py
            ${out}/bench_variants.json backends.embree.rays_per_s
            backends.embree:lane-by-lane.rays_per_s backends.embree:packet1.rays_per_s)
  set_tests_properties(cli.bench_variants_json_keys PROPERTIES DEPENDS cli.bench_variants_builtin)
endif()

get_filename_component(shared_maps "${PROJECT_SOURCE_DIR}/../shared/data/maps" ABSOLUTE)
if(EXISTS ${shared_maps}/home.yaml AND Python3_FOUND)
  add_test(NAME cli.map_info_home COMMAND ${cli} map info ${shared_maps}/home.yaml --json ${out}/info.json)
  add_test(NAME cli.map_info_json_keys
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py ${out}/info.json
            width height resolution_m origin elevation_min_m traversable_area_m2 octomap.nodes)
  set_tests_properties(cli.map_info_json_keys PROPERTIES DEPENDS cli.map_info_home)
endif()

# Bad input: a clear message naming the file or option, and a non-zero exit.
function(incline_cli_error name regex)
  add_test(NAME cli.error.${name} COMMAND ${cli} ${ARGN})
  set_tests_properties(cli.error.${name} PROPERTIES
    PASS_REGULAR_EXPRESSION "${regex}" WILL_FAIL FALSE)
  # A zero exit must fail the test even when the text matches.
  add_test(NAME cli.exit.${name}
    COMMAND ${CMAKE_COMMAND} -DCMD=${cli} "-DARGS=${ARGN}" -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake)
endfunction()
# An input that needs more memory than --max-memory: a message, not a
# swapping machine or the bare std::bad_alloc. (Not under AddressSanitizer
# or ThreadSanitizer: their shadow memory needs terabytes of address space,
# so the CLI sets no limit there.)
if(NOT INCLINE_SANITIZE MATCHES "address|thread")
  incline_cli_error(max_memory "out of memory \\(the limit: 0.1 GB, --max-memory\\) running: incline"
                    --max-memory 0.1 evaluate --route auto:5)
endif()
incline_cli_error(max_memory_negative "--max-memory: must be a finite number in \\[0"
                  --max-memory -1 evaluate)
file(WRITE ${out}/no_octomap.yaml "image: x.pgm\nresolution: 0.1\n")
file(WRITE ${out}/garbage.ot "not an octomap at all\n")
incline_cli_error(missing_map "missing\\.ot: file not found" raycast verify --map ${out}/missing.ot)
incline_cli_error(yaml_without_octomap "no_octomap\\.yaml: missing key 'octomap_file'"
                  raycast verify --map ${out}/no_octomap.yaml)
incline_cli_error(garbage_map "garbage\\.ot: not an OctoMap file" raycast bench --map ${out}/garbage.ot)
incline_cli_error(unknown_sensor "unknown sensor 'lidar9000'" raycast verify --map builtin --sensor lidar9000)
incline_cli_error(unknown_backend "unknown backend 'optix'" raycast bench --map builtin --backends optix)
incline_cli_error(unknown_backend_option "unknown option 'lanes' for embree"
                  raycast bench --map builtin --backends embree:lanes)
incline_cli_error(map_info_bad_yaml "no_octomap\\.yaml: missing key 'origin'" map info ${out}/no_octomap.yaml)
file(WRITE ${out}/floor.obj "v -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\nf 1 2 3 4\n")
add_test(NAME cli.map_build_floor
  COMMAND ${cli} map build --input ${out}/floor.obj --resolution 0.1 --seed 0,0 --out ${out}/floor.yaml)
add_test(NAME cli.map_render_floor COMMAND ${cli} map render ${out}/floor.yaml --out ${out}/floor.png)
set_tests_properties(cli.map_render_floor PROPERTIES DEPENDS cli.map_build_floor)
# A map built from a mesh keeps where its surfaces lie in the voxels
# (floor_centroids.bin beside the OctoMap) and loads it back.
add_test(NAME cli.map_info_floor_centroids
  COMMAND ${cli} map info ${out}/floor.yaml --json ${out}/floor_info.json)
set_tests_properties(cli.map_info_floor_centroids PROPERTIES DEPENDS cli.map_build_floor
                     PASS_REGULAR_EXPRESSION "centroids [1-9][0-9]* voxels \\(faces where the surface is\\)")
incline_cli_error(map_render_not_png "--out must name a .png file"
                  map render ${out}/floor.yaml --out ${out}/floor.jpg)
file(WRITE ${out}/nan.pcd "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\nnan nan nan\nnan nan nan\n")
file(WRITE ${out}/empty.pcd "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA ascii\n")
incline_cli_error(map_build_all_nan_cloud "nan\\.pcd: the point cloud has no finite points"
                  map build --input ${out}/nan.pcd --seed 0,0 --out ${out}/x.yaml)
incline_cli_error(map_build_empty_cloud "empty\\.pcd: the PCD holds no points \\(POINTS 0\\)"
                  map build --input ${out}/empty.pcd --seed 0,0 --out ${out}/x.yaml)
# A header key among the ascii rows (PCL reads it as one: 2.4 GB for this
# file before the fix; fuzz_cloud_file).
file(WRITE ${out}/key_row.pcd "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\nPOINTS 200000000\n1 2 3\n1 2 3\n")
incline_cli_error(map_build_pcd_key_among_rows
                  "key_row\\.pcd: row 1 of the ascii data starts with 'POINTS', a header key"
                  map build --input ${out}/key_row.pcd --seed 0,0 --out ${out}/x.yaml)
incline_cli_error(map_build_missing_input "missing\\.dae: file not found"
                  map build --input ${out}/missing.dae --seed 0,0 --out ${out}/x.yaml)
incline_cli_error(map_build_bad_seed "--seed must be X,Y or X,Y,Z"
                  map build --input ${out}/floor.obj --seed 1 --out ${out}/x.yaml)
incline_cli_error(map_build_implausible_resolution "--resolution must be in \\[0.001, 100\\] m"
                  map build --input ${out}/floor.obj --resolution 1e-9 --seed 0,0 --out ${out}/x.yaml)
incline_cli_error(map_build_seed_off_map "seed \\(50.*off the map"
                  map build --input ${out}/floor.obj --seed 50,0 --out ${out}/x.yaml)
incline_cli_error(bad_max_range "--max-range: must be a finite number in \\[0.001, 10000\\], got '-3'"
                  raycast verify --map builtin --max-range -3)
incline_cli_error(correction_unknown_sensor "unknown sensor 'sonar'"
                  bench correction --map builtin --sensor sonar)
incline_cli_error(correction_bad_step "--point-step must be >= 1"
                  bench correction --map builtin --point-step 0)
incline_cli_error(correction_no_particles "--particles: must be a whole number in \\[1, 100000\\], got '0'"
                  bench correction --map builtin --particles 0)
incline_cli_error(correction_unknown_backend "--backends: optix not in"
                  bench correction --map builtin --backends optix)
incline_cli_error(correction_missing_map "missing\\.yaml: file not found"
                  bench correction --map ${out}/missing.yaml)

# The evaluation commands on a small world written here: a floor and three walls.
file(WRITE ${out}/yard.obj "v -10 -10 0\nv 10 -10 0\nv 10 10 0\nv -10 10 0\n"
  "v 5 -10 0\nv 5 10 0\nv 5 10 2\nv 5 -10 2\n"
  "v -10 4 0\nv 10 4 0\nv 10 4 2\nv -10 4 2\n"
  "v -6 -10 0\nv -6 10 0\nv -6 10 2\nv -6 -10 2\n"
  "v 0 -10 0\nv 1 -10 0\nv 1 -10 2\nv 0 -10 2\n"
  "f 1 2 3 4\nf 5 6 7 8\nf 9 10 11 12\nf 13 14 15 16\nf 17 18 19 20\n")
file(WRITE ${out}/yard_route.csv "x,y\n-3,-3\n2,-3\n2,1\n-3,1\n")
file(WRITE ${out}/bad_route.csv "x,y\n-3,-3\n2;1\n")
add_test(NAME cli.simulate_yard
  COMMAND ${cli} simulate --world ${out}/yard.obj --route ${out}/yard_route.csv --sensors 2d
          --out ${out}/yard_run)
add_test(NAME cli.map_build_yard
  COMMAND ${cli} map build --input ${out}/yard.obj --resolution 0.1 --seed -3,-3
          --out ${out}/yard_map/yard.yaml)
add_test(NAME cli.localize_yard
  COMMAND ${cli} localize --map ${out}/yard_map/yard.yaml --run ${out}/yard_run
          --out ${out}/yard_loc --json ${out}/localize.json --quiet)
set_tests_properties(cli.localize_yard PROPERTIES DEPENDS "cli.simulate_yard;cli.map_build_yard")
add_test(NAME cli.localize_yard_terrain
  COMMAND ${cli} localize --map ${out}/yard_map/yard.yaml --run ${out}/yard_run --backend terrain
          --json ${out}/localize_terrain.json --quiet)
set_tests_properties(cli.localize_yard_terrain PROPERTIES DEPENDS "cli.simulate_yard;cli.map_build_yard")
# Told nothing of where the run starts: found from its first scans.
add_test(NAME cli.localize_yard_global
  COMMAND ${cli} localize --map ${out}/yard_map/yard.yaml --run ${out}/yard_run --global
          --json ${out}/localize_global.json --quiet)
set_tests_properties(cli.localize_yard_global PROPERTIES DEPENDS "cli.simulate_yard;cli.map_build_yard")
add_test(NAME cli.evaluate_yard
  COMMAND ${cli} evaluate --world ${out}/yard.obj --route ${out}/yard_route.csv --sensors 2d
          --backend embree --seed 3 --imu-noise 0.004 --json ${out}/evaluate.json
          --plots ${out}/yard_eval --report ${out}/yard_eval --quiet)
if(Python3_FOUND)
  add_test(NAME cli.localize_json_keys
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py ${out}/localize.json
            replay.corrections replay.realtime_factor metrics.translation_mean_m metrics.yaw_mean_rad)
  set_tests_properties(cli.localize_json_keys PROPERTIES DEPENDS cli.localize_yard)
  add_test(NAME cli.localize_terrain_json
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py
            ${out}/localize_terrain.json backend=terrain replay.corrections
            metrics.translation_mean_m)
  set_tests_properties(cli.localize_terrain_json PROPERTIES DEPENDS cli.localize_yard_terrain)
  add_test(NAME cli.localize_global_json
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py
            ${out}/localize_global.json replay.recoveries=1 metrics.translation_mean_m)
  set_tests_properties(cli.localize_global_json PROPERTIES DEPENDS cli.localize_yard_global)
  add_test(NAME cli.evaluate_json_keys
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py ${out}/evaluate.json
            translation_mean_m translation_max_m yaw_mean_rad yaw_max_rad correct_ms_mean
            realtime_factor replay.rays_per_particle.laser imu_noise_rad=0.004 seed=3)
  set_tests_properties(cli.evaluate_json_keys PROPERTIES DEPENDS cli.evaluate_yard)
  # One 80 MB cloud in a run (5 million points in a scan): replayed within
  # 1 GB resident (it took 4.1 GB once) and scored.
  add_test(NAME cli.localize_80mb_cloud_in_a_run
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_big_cloud.py ${cli}
            ${out}/big_cloud)
  set_tests_properties(cli.localize_80mb_cloud_in_a_run PROPERTIES TIMEOUT 300)
  # The report page renders in headless Chromium with no console message.
  add_test(NAME cli.report_renders
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_report.py
            ${out}/yard_eval/report.html ${out}/yard_eval/report.png 4)
  set_tests_properties(cli.report_renders PROPERTIES DEPENDS cli.evaluate_yard
                       SKIP_RETURN_CODE 77 TIMEOUT 300)
  # Carried 1 m at 8 s: noticed, searched for and found.
  add_test(NAME cli.evaluate_kidnap
    COMMAND ${cli} evaluate --world ${out}/yard.obj --route ${out}/yard_route.csv --sensors 2d
            --kidnap 8:0.8,-0.6,0.2 --json ${out}/kidnap.json --plots ${out}/kidnap --quiet)
  add_test(NAME cli.evaluate_kidnap_json
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py ${out}/kidnap.json
            kidnaps.0.t=8.0 kidnaps.0.detect_quality_s kidnaps.0.recovery_s
            kidnap_rules.trace_factor=3.0 replay.recoveries false_confidence
            false_good_quality confident_fraction)
  set_tests_properties(cli.evaluate_kidnap_json PROPERTIES DEPENDS cli.evaluate_kidnap)
  # Told nothing of where it starts, at a random pose on the yard.
  add_test(NAME cli.evaluate_global
    COMMAND ${cli} evaluate --world ${out}/yard.obj --route auto:25 --start random --global
            --sensors 2d --seed 4 --json ${out}/global.json --quiet)
  add_test(NAME cli.evaluate_global_json
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py ${out}/global.json
            init=global start=random global_converged_s start_pose.2 replay.recoveries)
  set_tests_properties(cli.evaluate_global_json PROPERTIES DEPENDS cli.evaluate_global)
endif()
# Two levels at one (x, y): the bridge world of bench/levels/, its map keeps
# the deck over the road, and the trial script's global run from the deck
# (2D alone) finds it.
add_test(NAME cli.levels_bridge_world
  COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/levels/bridge_world.py ${out}/levels)
add_test(NAME cli.levels_bridge_map
  COMMAND ${cli} map build --input ${out}/levels/bridge.obj --seed 0,-12
          --out ${out}/levels/map.yaml)
set_tests_properties(cli.levels_bridge_map PROPERTIES DEPENDS cli.levels_bridge_world)
add_test(NAME cli.levels_bridge_map_info COMMAND ${cli} map info ${out}/levels/map.yaml)
set_tests_properties(cli.levels_bridge_map_info PROPERTIES DEPENDS cli.levels_bridge_map
  PASS_REGULAR_EXPRESSION "levels +[0-9]+ more beside the cells' first \\([1-9][0-9]+ traversable\\)")
add_test(NAME cli.levels_trials_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${out}/levels_trials)
add_test(NAME cli.levels_trials_smoke
  COMMAND ${CMAKE_COMMAND} -E env INCLINE=${cli}
          ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/levels/trials.py ${out}/levels_trials
          --seeds 1 --sensors 2d --modes global --routes over_then_under)
set_tests_properties(cli.levels_trials_smoke PROPERTIES DEPENDS cli.levels_trials_clean)
add_test(NAME cli.levels_trials_summary
  COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py
          ${out}/levels_trials/summary.json "summary.global 2d.converged_within=1.0"
          "summary.global 2d.false_confidence=0.0")
set_tests_properties(cli.levels_trials_summary PROPERTIES DEPENDS cli.levels_trials_smoke)
# A survey's point cloud (bench/survey/): the built-in world's lidar scans
# at their true poses, one PCD, a map built from it that keeps where its
# points lie in each voxel (seeded 3 m ahead of the start: a lidar never
# sees the ground under itself).
add_test(NAME cli.survey_run
  COMMAND ${cli} simulate --world builtin --route builtin --sensors 3d --seed 3
          --out ${out}/survey/run)
add_test(NAME cli.survey_cloud
  COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/survey/survey_cloud.py
          ${out}/survey/cloud.pcd ${out}/survey/run --every 20)
set_tests_properties(cli.survey_cloud PROPERTIES DEPENDS cli.survey_run)
add_test(NAME cli.survey_map
  COMMAND ${cli} map build --input ${out}/survey/cloud.pcd --seed -4,-10
          --out ${out}/survey/map.yaml)
set_tests_properties(cli.survey_map PROPERTIES DEPENDS cli.survey_cloud)
add_test(NAME cli.survey_map_info COMMAND ${cli} map info ${out}/survey/map.yaml)
set_tests_properties(cli.survey_map_info PROPERTIES DEPENDS cli.survey_map
  PASS_REGULAR_EXPRESSION "centroids +[1-9][0-9]+ voxels")
# A run folder that is not there: its name and a non-zero exit.
set(survey_absent ${PROJECT_SOURCE_DIR}/bench/survey/survey_cloud.py ${out}/survey/none.pcd
    ${out}/survey/absent_run)
add_test(NAME cli.error.survey_cloud_no_run COMMAND ${Python_EXECUTABLE} ${survey_absent})
set_tests_properties(cli.error.survey_cloud_no_run PROPERTIES
  PASS_REGULAR_EXPRESSION "absent_run: .*ground_truth.tum")
add_test(NAME cli.exit.survey_cloud_no_run
  COMMAND ${CMAKE_COMMAND} -DCMD=${Python_EXECUTABLE} "-DARGS=${survey_absent}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake)
# Smokes of the kidnap and global-localization trial scripts (bench/kidnap/).
if(TARGET _incline)
  add_test(NAME cli.kidnap_trials_smoke
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${INCLINE_PYTHON_BUILD_DIR} INCLINE=${cli}
            ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/kidnap/trials.py ${out}/kidnap_trials
            --world ${out}/yard.obj --routes ${out}/yard_route.csv --trials 1 --sensors 2d
            --min-before 6 --min-after 6 --plots 0)
  add_test(NAME cli.global_trials_smoke
    COMMAND ${CMAKE_COMMAND} -E env INCLINE=${cli}
            ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/kidnap/global_trials.py
            ${out}/global_trials --world ${out}/yard.obj --trials 1 --sensors 2d --route-m 20)
  add_test(NAME cli.kidnap_trials_summary
    COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py
            ${out}/kidnap_trials/summary.json summary.trials=1 summary.recovered trials.0.kidnap)
  set_tests_properties(cli.kidnap_trials_summary PROPERTIES DEPENDS cli.kidnap_trials_smoke)
endif()
# Smoke of the long-run memory script (bench/longrun/memory.py): 30 s of
# 2D data replayed, its resident size sampled.
add_test(NAME cli.longrun_memory_smoke
  COMMAND ${CMAKE_COMMAND} -E env INCLINE=${cli}
          ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/longrun/memory.py ${out}/longrun
          --minutes 0.5 --sensors 2d)
add_test(NAME cli.longrun_memory_json
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py ${out}/longrun/memory.json
          peak_rss_mb growth_after_10pct_mb rss_mb_at_end realtime_factor)
set_tests_properties(cli.longrun_memory_json PROPERTIES DEPENDS cli.longrun_memory_smoke)
incline_cli_error(evaluate_random_start_csv_route "a random start needs an auto route"
                  evaluate --world ${out}/yard.obj --route ${out}/yard_route.csv --start random)
incline_cli_error(evaluate_bad_start "--start: anywhere not in"
                  evaluate --world ${out}/yard.obj --route auto:25 --start anywhere)
incline_cli_error(evaluate_set_unknown_key "--set: unknown key 'particles' \\(known: "
                  evaluate --world ${out}/yard.obj --route ${out}/yard_route.csv --set particles=5)
incline_cli_error(evaluate_set_unknown_source "--set: key 'correction_sources.rear' names no source"
                  evaluate --world ${out}/yard.obj --route ${out}/yard_route.csv --sensors 2d
                  --set correction_sources.rear.max_readings=5)
incline_cli_error(negative_threads "--threads: must be a whole number in \\[0, 4096\\], got '-3'"
                  --threads -3 evaluate --world ${out}/yard.obj --route ${out}/yard_route.csv)
# A PLY face indexing past its vertices (Assimp passes it through): named, no crash.
file(WRITE ${out}/bad_face.ply "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
file(WRITE ${out}/bad_face_route.csv "0,0\n0.5,0\n")
# A PLY cut inside its header: Debian's Assimp loops for ever on it (found
# by fuzz_mesh_file); refused before Assimp sees it.
file(WRITE ${out}/cut_header.ply "ply\nformat ascii 1.0\nelement vertex 3\n")
incline_cli_error(map_build_cut_ply_header "cut_header\\.ply: truncated PLY header \\(no end_header\\)"
                  map build --input ${out}/cut_header.ply --seed 0,0 --out ${out}/cut/m.yaml)
set_tests_properties(cli.error.map_build_cut_ply_header PROPERTIES TIMEOUT 30)
file(WRITE ${out}/huge_triangle.obj "v -1500 -1500 0\nv 1500 -1500 0\nv 0 1500 0\nf 1 2 3\n")
incline_cli_error(map_build_huge_triangle
                  "huge_triangle\\.obj: cannot voxelise: voxelise_triangles: the triangles cover about [0-9]+ voxels at 0.100000 m, more than the limit"
                  map build --input ${out}/huge_triangle.obj --seed 0,0 --out ${out}/huge/m.yaml)
incline_cli_error(map_build_ply_face_past_vertices
                  "bad_face\\.ply: mesh 0 face 0 indexes vertex 7 of a mesh with 3 vertices"
                  map build --input ${out}/bad_face.ply --seed 0,0 --out ${out}/bad_face/m.yaml)
incline_cli_error(simulate_ply_face_past_vertices
                  "bad_face\\.ply: mesh 0 face 0 indexes vertex 7 of a mesh with 3 vertices"
                  simulate --world ${out}/bad_face.ply --route ${out}/bad_face_route.csv
                  --sensors 2d --out ${out}/bad_face_run)
incline_cli_error(map_build_mesh_without_seed "--seed: give X,Y \\(required but for builtin\\)"
                  map build --input ${out}/yard.obj --out ${out}/noseed.yaml)
incline_cli_error(evaluate_bad_kidnap "kidnap '8:1,2': expected T:DX,DY,DYAW \\(4 numbers\\)"
                  evaluate --world ${out}/yard.obj --route ${out}/yard_route.csv --kidnap 8:1,2)
incline_cli_error(evaluate_kidnap_after_the_run "kidnap at 9000.000000 s: must be after the settle"
                  evaluate --world ${out}/yard.obj --route ${out}/yard_route.csv --sensors 2d
                  --kidnap 9000:1,0,0)
incline_cli_error(localize_missing_run "no_run/run\\.yaml: file not found"
                  localize --map ${out}/yard_map/yard.yaml --run ${out}/no_run)
incline_cli_error(evaluate_bad_sensor "sensors: unknown sensor 'sonar'"
                  evaluate --world ${out}/yard.obj --route ${out}/yard_route.csv --sensors sonar)
incline_cli_error(evaluate_bad_imu_noise "imu noise must be in \\[0, 0.5\\] rad"
                  evaluate --world ${out}/yard.obj --route ${out}/yard_route.csv --imu-noise -1)
incline_cli_error(evaluate_bad_route "bad_route\\.csv:3: expected 'x,y'"
                  evaluate --world ${out}/yard.obj --route ${out}/bad_route.csv)
incline_cli_error(evaluate_missing_world "missing\\.obj: file not found"
                  evaluate --world ${out}/missing.obj)
incline_cli_error(evaluate_bad_offset "init-offset"
                  evaluate --world ${out}/yard.obj --init-offset 1,2)
# The yard's wall stands between the route and the world's edge.
incline_cli_error(simulate_route_through_wall "the route runs into something solid at \\(5.0"
                  simulate --world ${out}/yard.obj --route ${out}/far_route.csv --out ${out}/far)
file(WRITE ${out}/far_route.csv "x,y\n-3,-3\n40,-3\n")

# Presets: an unknown one, or one given beside a config file (which names its own).
file(WRITE ${out}/laser_only.yaml "correction_sources:\n  laser: {type: laser}\n")
incline_cli_error(unknown_preset "--preset: fast not in"
                  evaluate --world ${out}/yard.obj --route ${out}/yard_route.csv --preset fast)
incline_cli_error(preset_and_config "preset: give a preset or a config file"
                  evaluate --world ${out}/yard.obj --route ${out}/yard_route.csv --sensors 2d
                  --preset paper --config ${out}/laser_only.yaml)

# Generated outdoor worlds: written as PLY, read back as a world and a map input.
add_test(NAME cli.world_generate
  COMMAND ${cli} world generate --size-m 80.5 --seed 3 --out ${out}/outdoor.ply --json ${out}/outdoor.json)
add_test(NAME cli.map_build_outdoor
  COMMAND ${cli} map build --input outdoor:60:1 --resolution 0.2 --seed 0,0 --out ${out}/outdoor_map/o.yaml)
add_test(NAME cli.map_build_outdoor_ply
  COMMAND ${cli} map build --input ${out}/outdoor.ply --resolution 0.25 --seed 0,0 --out ${out}/outdoor_ply/o.yaml)
set_tests_properties(cli.map_build_outdoor_ply PROPERTIES DEPENDS cli.world_generate)
if(Python3_FOUND)
  add_test(NAME cli.world_generate_json_keys
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py ${out}/outdoor.json
            spec=outdoor:80.5:3 triangles buildings roads road_lines trees poles fences walls vehicles)
  set_tests_properties(cli.world_generate_json_keys PROPERTIES DEPENDS cli.world_generate)
endif()
# The scaling script end to end on one small world and a short auto route
# (the full report runs 125-1000 m: bench/reports/*-outdoor-scale).
if(Python3_FOUND)
  add_test(NAME cli.outdoor_scale_smoke
    COMMAND ${CMAKE_COMMAND} -E env INCLINE=$<TARGET_FILE:incline> PYTHON=${Python3_EXECUTABLE}
            bash ${PROJECT_SOURCE_DIR}/bench/outdoor_scale/run.sh ${out}/outdoor_scale 60 0.25 2 20 1)
  add_test(NAME cli.outdoor_scale_table
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py
            ${out}/outdoor_scale/summary.json rows loglog_slope_vs_area)
  set_tests_properties(cli.outdoor_scale_table PROPERTIES DEPENDS cli.outdoor_scale_smoke)
endif()
incline_cli_error(bench_bad_poses "--poses must be spread or converged"
                  raycast bench --map builtin --poses clustered)
incline_cli_error(bench_bad_order "--order must be particle-major or beam-major"
                  raycast bench --map builtin --order random)
incline_cli_error(evaluate_bad_auto_route "expected auto:LENGTH_M"
                  evaluate --route auto:-5 --json ${out}/x.json)
incline_cli_error(world_generate_not_ply "--out must name a .ply file"
                  world generate --size-m 50 --out ${out}/w.obj)
incline_cli_error(world_generate_too_big "size must be in \\[20, 2000\\] m"
                  world generate --size-m 9000 --out ${out}/w.ply)
incline_cli_error(evaluate_bad_outdoor_spec "world 'outdoor:big:1': bad size"
                  evaluate --world outdoor:big:1 --json ${out}/x.json)
incline_cli_error(map_build_bad_outdoor_spec "world 'outdoor:100': no seed"
                  map build --input outdoor:100 --seed 0,0 --out ${out}/x.yaml)

# Numeric flags: no NaN, no wrap of a negative seed or thread count, no
# workload far beyond what a machine holds.
incline_cli_error(raycast_negative_threads "--threads: must be a whole number in \\[0, 4096\\], got '-3'"
                  raycast bench --map builtin --threads -3)
incline_cli_error(raycast_negative_seed "--seed: must be a whole number in \\[0, "
                  raycast bench --map builtin --seed -1)
incline_cli_error(raycast_huge_particles "--particles: must be a whole number in \\[1, 100000\\]"
                  raycast bench --map builtin --particles 100000000)
incline_cli_error(raycast_too_many_rays "= 13107200000 rays, more than the limit of 20000000"
                  raycast bench --map builtin --particles 100000 --sensor os1-128)
incline_cli_error(verify_nan_agreement "--min-agreement: must be a finite number in \\[0, 1\\], got 'nan'"
                  raycast verify --map builtin --min-agreement nan)
incline_cli_error(bench_correction_negative_threads "--threads: must be a whole number"
                  bench correction --map builtin --threads -1)
incline_cli_error(evaluate_nan_settle "--settle: must be a finite number in \\[0, 1e\\+06\\], got 'nan'"
                  evaluate --world ${out}/yard.obj --route ${out}/yard_route.csv --settle nan)
incline_cli_error(evaluate_negative_seed "--seed: must be a whole number"
                  evaluate --world ${out}/yard.obj --route ${out}/yard_route.csv --seed -1)
incline_cli_error(world_generate_negative_seed "--seed: must be a whole number"
                  world generate --size-m 50 --seed -2 --out ${out}/w.ply)
# A score of nothing is an error, not "0.000 m": a settle time longer than
# the run, a config naming none of the run's sensors.
incline_cli_error(evaluate_settle_past_the_run "nothing to score: [0-9]+ corrections, none within"
                  evaluate --world ${out}/yard.obj --route ${out}/yard_route.csv --sensors 2d
                  --settle 100000)
file(WRITE ${out}/other_sensor.yaml "correction_sources:\n  rear_laser: {type: laser}\n")
incline_cli_error(evaluate_config_names_no_run_sensor "names none of the run's sensors \\(laser\\)"
                  evaluate --world ${out}/yard.obj --route ${out}/yard_route.csv --sensors 2d
                  --config ${out}/other_sensor.yaml)

# ROS 2 bags: the shared real bags (skipped when absent), and bad bags.
get_filename_component(shared_bags "${PROJECT_SOURCE_DIR}/../shared/data/bags" ABSOLUTE)
set(neato ${shared_bags}/danpark13_neato_obstacle_avoider)
if(EXISTS ${neato}/metadata.yaml AND Python3_FOUND AND Python_FOUND)
  add_test(NAME cli.bag_info_neato COMMAND ${cli} bag info ${neato} --json ${out}/bag_info.json)
  add_test(NAME cli.bag_info_json_keys
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py ${out}/bag_info.json
            storage=sqlite3 topics.0.name topics.0.type topics.0.count duration_s frames.0.parent
            messages=1545)
  set_tests_properties(cli.bag_info_json_keys PROPERTIES DEPENDS cli.bag_info_neato)
  add_test(NAME cli.bag_info_mcap
    COMMAND ${cli} bag info ${shared_bags}/abitobot_imu_jointstates_mcap)
  set_tests_properties(cli.bag_info_mcap PROPERTIES
    PASS_REGULAR_EXPRESSION "/imu/data +sensor_msgs/msg/Imu +4712")
  # The Neato end to end: a flat map from its own scans at its odometry's
  # poses, then localized on it with the defaults, recovery on: on this bag
  # (2-40 returns per scan, quality around the low threshold) its searches
  # once carried the estimate 3 m away (27 of 29 adopted).
  add_test(NAME cli.bag_map_neato
    COMMAND ${cli} bag map ${neato} --out ${out}/neato_map.yaml --config
            ${CMAKE_CURRENT_SOURCE_DIR}/neato.yaml)
  add_test(NAME cli.bag_convert_neato
    COMMAND ${cli} bag convert ${neato} --out ${out}/neato_run --config
            ${CMAKE_CURRENT_SOURCE_DIR}/neato.yaml)
  add_test(NAME cli.localize_bag_neato
    COMMAND ${cli} localize --bag ${neato} --map ${out}/neato_map.yaml --config
            ${CMAKE_CURRENT_SOURCE_DIR}/neato.yaml --out ${out}/neato_loc
            --report ${out}/neato_report --quiet --json ${out}/neato_loc.json)
  set_tests_properties(cli.localize_bag_neato PROPERTIES DEPENDS cli.bag_map_neato)
  # numpy: Debian's interpreter, the one the Python module is built for.
  # One seed's outcome on this bag is chance, so the claim is over 20 seeds:
  # all 20 follow the odometry (no jump over 0.5 m, never 0.5 m off it); 5
  # did when a search was judged on the readings that chose it, 15 when it
  # was judged on the 10 others of a 21-reading scan.
  add_test(NAME cli.localize_bag_neato_follows_odometry
    COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_bag_seeds.py ${cli} ${neato}
            ${out}/neato_map.yaml ${CMAKE_CURRENT_SOURCE_DIR}/neato.yaml
            ${out}/neato_run/odometry.csv ${out}/neato_seeds 20 18)
  set_tests_properties(cli.localize_bag_neato_follows_odometry PROPERTIES
    DEPENDS "cli.bag_map_neato;cli.bag_convert_neato" TIMEOUT 600)
  add_test(NAME cli.localize_bag_json_keys
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_json.py ${out}/neato_loc.json
            bag.base_frame=base_footprint bag.odometry=/odom bag.sources.0.topic=/scan
            bag.time_origin_ns replay.corrections)
  set_tests_properties(cli.localize_bag_json_keys PROPERTIES DEPENDS cli.localize_bag_neato)
  # A run without truth: no error chart, the other three.
  add_test(NAME cli.report_bag_renders
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_report.py
            ${out}/neato_report/report.html ${out}/neato_report/report.png 3)
  set_tests_properties(cli.report_bag_renders PROPERTIES DEPENDS cli.localize_bag_neato
                       SKIP_RETURN_CODE 77 TIMEOUT 300)
  incline_cli_error(bag_unknown_topic "source 'front' reads topic /front_scan, which is not in the bag"
                    bag convert ${neato} --out ${out}/never --config ${out}/front.yaml)
  file(WRITE ${out}/front.yaml "correction_sources:\n  front: {type: laser, topic: /front_scan}\n")
  incline_cli_error(bag_wrong_type "odometry topic /scan is sensor_msgs/msg/LaserScan"
                    bag convert ${neato} --out ${out}/never --odom-topic /scan)
endif()
file(MAKE_DIRECTORY ${out}/empty_bag)
incline_cli_error(bag_no_metadata "empty_bag: no metadata.yaml in the bag folder"
                  bag info ${out}/empty_bag)
incline_cli_error(bag_missing "missing_bag: no such bag folder or file" bag info ${out}/missing_bag)
file(WRITE ${out}/not_a_bag.mcap "hello")
incline_cli_error(bag_wrong_magic "not_a_bag\\.mcap: neither an MCAP nor a SQLite3 file"
                  bag info ${out}/not_a_bag.mcap)
incline_cli_error(localize_run_and_bag "excludes" localize --run ${out}/r --bag ${out}/b --map m.yaml)
