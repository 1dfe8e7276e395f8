add_executable(core_tests
  core/alignment_cases_test.cc
  core/alignment_check_test.cc
  core/alignment_constraint_test.cc
  core/alignment_exhaustive_test.cc
  core/body_model_test.cc
  core/json_io_test.cc
  core/reference_alignment.cc
  core/test_trees.cc
  core/weighted_tree_test.cc
)
target_link_libraries(core_tests PRIVATE poseinit::core GTest::gtest GTest::gtest_main)
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60)

if(NOT POSEINIT_CORE_ONLY)
  add_executable(visualhull_tests
    visualhull/camera_check_test.cc
    visualhull/camera_formats_test.cc
    visualhull/camera_test.cc
    visualhull/gltf_test.cc
    visualhull/hull_test.cc
    visualhull/input_limits_test.cc
    visualhull/mesh_test.cc
    visualhull/render_test.cc
    visualhull/rig_test.cc
    visualhull/silhouette_set_test.cc
    visualhull/surface_test.cc
    visualhull/synthetic_human_test.cc
  )
  target_link_libraries(visualhull_tests PRIVATE poseinit::visualhull
    ${OpenCV_LIBS} OpenMeshCore GTest::gtest GTest::gtest_main)
  target_include_directories(visualhull_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(visualhull_tests PRIVATE
    POSEINIT_SHARED_DATA="${POSEINIT_SHARED_DATA}")
  gtest_discover_tests(visualhull_tests DISCOVERY_TIMEOUT 60)

  add_executable(skeleton_tests skeleton/mesh_repair_test.cc skeleton/skeleton_test.cc
    skeleton/skeleton_tree_test.cc)
  target_link_libraries(skeleton_tests PRIVATE poseinit::skeleton poseinit::visualhull Threads::Threads
    nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(skeleton_tests PRIVATE
    POSEINIT_SHARED_DATA="${POSEINIT_SHARED_DATA}")
  gtest_discover_tests(skeleton_tests DISCOVERY_TIMEOUT 60)

  add_executable(pipeline_tests
    pipeline/bench_align_test.cc
    pipeline/bench_label_mesh_test.cc
    pipeline/bench_skeleton_test.cc
    pipeline/evaluate_test.cc
    pipeline/label_test.cc
    pipeline/mesh_prep_test.cc
    pipeline/overlay_test.cc
    pipeline/score_test.cc
    pipeline/skeleton_cache_test.cc
    pipeline/tree_choice_test.cc
  )
  target_link_libraries(pipeline_tests PRIVATE poseinit::pipeline poseinit::core
    nlohmann_json::nlohmann_json ${OpenCV_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(pipeline_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(pipeline_tests PRIVATE
    POSEINIT_SHARED_DATA="${POSEINIT_SHARED_DATA}"
    POSEINIT_TESTDATA="${CMAKE_SOURCE_DIR}/testdata")
  gtest_discover_tests(pipeline_tests DISCOVERY_TIMEOUT 60)

  # Limits of the readers and the aligner, and the pose-file and
  # ground-truth errors (needs visualhull and pipeline).
  add_executable(limits_tests core/limits_test.cc)
  target_link_libraries(limits_tests PRIVATE poseinit::pipeline poseinit::visualhull
    poseinit::core nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  gtest_discover_tests(limits_tests DISCOVERY_TIMEOUT 60)

  add_executable(json_limits_cli_tests e2e/json_limits_cli_test.cc)
  target_link_libraries(json_limits_cli_tests PRIVATE GTest::gtest GTest::gtest_main)
  target_compile_definitions(json_limits_cli_tests PRIVATE
    POSEINIT_EXE="$<TARGET_FILE:poseinit>")
  add_dependencies(json_limits_cli_tests poseinit)
  gtest_discover_tests(json_limits_cli_tests DISCOVERY_TIMEOUT 60)

  add_executable(cli_tests e2e/cli_test.cc)
  target_link_libraries(cli_tests PRIVATE poseinit::core GTest::gtest GTest::gtest_main)
  target_compile_definitions(cli_tests PRIVATE
    POSEINIT_EXE="$<TARGET_FILE:poseinit>"
    POSEINIT_TESTDATA="${CMAKE_SOURCE_DIR}/testdata")
  add_dependencies(cli_tests poseinit)
  gtest_discover_tests(cli_tests DISCOVERY_TIMEOUT 60)

  add_executable(label_cli_tests e2e/label_cli_test.cc)
  target_link_libraries(label_cli_tests PRIVATE nlohmann_json::nlohmann_json
    GTest::gtest GTest::gtest_main)
  target_compile_definitions(label_cli_tests PRIVATE
    POSEINIT_EXE="$<TARGET_FILE:poseinit>"
    POSEINIT_TESTDATA="${CMAKE_SOURCE_DIR}/testdata")
  add_dependencies(label_cli_tests poseinit)
  gtest_discover_tests(label_cli_tests DISCOVERY_TIMEOUT 60)

  add_executable(input_cli_tests e2e/input_cli_test.cc)
  target_link_libraries(input_cli_tests PRIVATE GTest::gtest GTest::gtest_main)
  target_compile_definitions(input_cli_tests PRIVATE POSEINIT_EXE="$<TARGET_FILE:poseinit>")
  add_dependencies(input_cli_tests poseinit)
  gtest_discover_tests(input_cli_tests DISCOVERY_TIMEOUT 60)

  add_executable(outputs_cli_tests e2e/outputs_cli_test.cc)
  target_link_libraries(outputs_cli_tests PRIVATE nlohmann_json::nlohmann_json
    GTest::gtest GTest::gtest_main)
  target_compile_definitions(outputs_cli_tests PRIVATE
    POSEINIT_EXE="$<TARGET_FILE:poseinit>"
    POSEINIT_TESTDATA="${CMAKE_SOURCE_DIR}/testdata")
  add_dependencies(outputs_cli_tests poseinit)
  gtest_discover_tests(outputs_cli_tests DISCOVERY_TIMEOUT 60)

  add_executable(determinism_cli_tests e2e/determinism_cli_test.cc)
  target_link_libraries(determinism_cli_tests PRIVATE nlohmann_json::nlohmann_json
    GTest::gtest GTest::gtest_main)
  target_compile_definitions(determinism_cli_tests PRIVATE
    POSEINIT_EXE="$<TARGET_FILE:poseinit>"
    POSEINIT_TESTDATA="${CMAKE_SOURCE_DIR}/testdata")
  add_dependencies(determinism_cli_tests poseinit)
  gtest_discover_tests(determinism_cli_tests DISCOVERY_TIMEOUT 60)

  add_executable(skeleton_cli_tests e2e/skeleton_cli_test.cc)
  target_link_libraries(skeleton_cli_tests PRIVATE poseinit::core GTest::gtest GTest::gtest_main)
  target_compile_definitions(skeleton_cli_tests PRIVATE
    POSEINIT_EXE="$<TARGET_FILE:poseinit>"
    POSEINIT_TESTDATA="${CMAKE_SOURCE_DIR}/testdata")
  add_dependencies(skeleton_cli_tests poseinit)
  gtest_discover_tests(skeleton_cli_tests DISCOVERY_TIMEOUT 60)
  add_executable(camera_formats_cli_tests e2e/camera_formats_cli_test.cc)
  target_link_libraries(camera_formats_cli_tests PRIVATE nlohmann_json::nlohmann_json
    ${OpenCV_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(camera_formats_cli_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(camera_formats_cli_tests PRIVATE
    POSEINIT_EXE="$<TARGET_FILE:poseinit>"
    POSEINIT_SHARED_DATA="${POSEINIT_SHARED_DATA}"
    POSEINIT_TESTDATA="${CMAKE_SOURCE_DIR}/testdata")
  add_dependencies(camera_formats_cli_tests poseinit)
  gtest_discover_tests(camera_formats_cli_tests DISCOVERY_TIMEOUT 60)

  add_executable(real_inputs_cli_tests e2e/real_inputs_cli_test.cc)
  target_link_libraries(real_inputs_cli_tests PRIVATE nlohmann_json::nlohmann_json
    ${OpenCV_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(real_inputs_cli_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(real_inputs_cli_tests PRIVATE
    POSEINIT_EXE="$<TARGET_FILE:poseinit>"
    POSEINIT_SHARED_DATA="${POSEINIT_SHARED_DATA}"
    POSEINIT_TESTDATA="${CMAKE_SOURCE_DIR}/testdata")
  add_dependencies(real_inputs_cli_tests poseinit)
  gtest_discover_tests(real_inputs_cli_tests DISCOVERY_TIMEOUT 60)

  add_executable(cameras_check_cli_tests e2e/cameras_check_cli_test.cc)
  target_link_libraries(cameras_check_cli_tests PRIVATE nlohmann_json::nlohmann_json
    ${OpenCV_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(cameras_check_cli_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(cameras_check_cli_tests PRIVATE
    POSEINIT_EXE="$<TARGET_FILE:poseinit>"
    POSEINIT_SHARED_DATA="${POSEINIT_SHARED_DATA}"
    POSEINIT_TESTDATA="${CMAKE_SOURCE_DIR}/testdata")
  add_dependencies(cameras_check_cli_tests poseinit)
  gtest_discover_tests(cameras_check_cli_tests DISCOVERY_TIMEOUT 60)

  add_executable(gltf_cli_tests e2e/gltf_cli_test.cc)
  target_link_libraries(gltf_cli_tests PRIVATE nlohmann_json::nlohmann_json
    ${OpenCV_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(gltf_cli_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(gltf_cli_tests PRIVATE
    POSEINIT_EXE="$<TARGET_FILE:poseinit>"
    POSEINIT_SHARED_DATA="${POSEINIT_SHARED_DATA}"
    POSEINIT_TESTDATA="${CMAKE_SOURCE_DIR}/testdata")
  add_dependencies(gltf_cli_tests poseinit)
  gtest_discover_tests(gltf_cli_tests DISCOVERY_TIMEOUT 60)
endif()
