# libFuzzer targets for poseinit's readers (POSEINIT_FUZZ=ON, clang only; run
# them with scripts/fuzz). Every library is compiled with
# -fsanitize=fuzzer-no-link (the top-level CMakeLists.txt) and, through
# POSEINIT_SANITIZE, address and undefined; the targets link libFuzzer's main.
function(poseinit_fuzz_target name source reader)
  add_executable(fuzz_${name} ${source})
  target_compile_definitions(fuzz_${name} PRIVATE POSEINIT_FUZZ_READER=${reader} ${ARGN})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE poseinit::core poseinit::visualhull)
  list(APPEND POSEINIT_FUZZ_TARGETS fuzz_${name})
  set(POSEINIT_FUZZ_TARGETS ${POSEINIT_FUZZ_TARGETS} PARENT_SCOPE)
endfunction()

poseinit_fuzz_target(tree_json fuzz_text.cc 1)
poseinit_fuzz_target(alignment_json fuzz_text.cc 2)
poseinit_fuzz_target(pose_json fuzz_text.cc 3)
# The ground-truth reader is the one pipeline source it needs (score.cc needs
# only core and the JSON library), not the pipeline library with its CGAL.
poseinit_fuzz_target(ground_truth fuzz_text.cc 4)
target_sources(fuzz_ground_truth PRIVATE ${CMAKE_SOURCE_DIR}/pipeline/src/score.cc)
target_include_directories(fuzz_ground_truth PRIVATE ${CMAKE_SOURCE_DIR}/pipeline/include)
target_link_libraries(fuzz_ground_truth PRIVATE nlohmann_json::nlohmann_json)

poseinit_fuzz_target(camera_yaml fuzz_file.cc 1 POSEINIT_FUZZ_FILE="cameras.yaml")
poseinit_fuzz_target(camera_xml fuzz_file.cc 1 POSEINIT_FUZZ_FILE="cameras.xml")
poseinit_fuzz_target(camera_middlebury fuzz_file.cc 1 POSEINIT_FUZZ_FILE="fuzz_par.txt")
# Not cameras.txt: that name is COLMAP's.
poseinit_fuzz_target(camera_matrices fuzz_file.cc 1 POSEINIT_FUZZ_FILE="rig.txt")
# Formats whose sizes may be missing are read as label and hull read them
# (a size left unknown, for the masks to give).
poseinit_fuzz_target(camera_projections fuzz_file.cc 1 POSEINIT_FUZZ_FILE="projections.txt"
                     POSEINIT_FUZZ_UNKNOWN_SIZE)
poseinit_fuzz_target(camera_toml fuzz_file.cc 1 POSEINIT_FUZZ_FILE="calibration.toml")
poseinit_fuzz_target(camera_opencv fuzz_file.cc 1 POSEINIT_FUZZ_FILE="calibration.yml"
                     POSEINIT_FUZZ_UNKNOWN_SIZE)
# A COLMAP model is a folder of two files: the input is cut in two (fuzz_file.cc).
poseinit_fuzz_target(camera_colmap_text fuzz_file.cc 1 POSEINIT_FUZZ_FILE="model/cameras.txt"
                     POSEINIT_FUZZ_SECOND_FILE="model/images.txt" POSEINIT_FUZZ_PATH="model")
poseinit_fuzz_target(camera_colmap_bin fuzz_file.cc 1 POSEINIT_FUZZ_FILE="model/cameras.bin"
                     POSEINIT_FUZZ_SECOND_FILE="model/images.bin" POSEINIT_FUZZ_PATH="model")
foreach(format obj off ply stl gltf glb)
  poseinit_fuzz_target(mesh_${format} fuzz_file.cc 2 POSEINIT_FUZZ_FILE="mesh.${format}")
endforeach()

add_custom_target(fuzz_targets DEPENDS ${POSEINIT_FUZZ_TARGETS})
