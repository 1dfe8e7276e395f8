add_library(poseinit_pipeline
  src/bench_align.cc
  src/bench_hull.cc
  src/bench_label_mesh.cc
  src/bench_pipeline.cc
  src/bench_render.cc
  src/bench_skeleton.cc
  src/bench_synth.cc
  src/camera_check.cc
  src/evaluate.cc
  src/label.cc
  src/labels_io.cc
  src/mesh_decimate.cc
  src/mesh_prep.cc
  src/overlay.cc
  src/plot.cc
  src/score.cc
  src/skeleton_io.cc
  src/subject.cc
  src/tree_choice.cc
)
add_library(poseinit::pipeline ALIAS poseinit_pipeline)
target_include_directories(poseinit_pipeline PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(poseinit_pipeline
  PUBLIC poseinit::core poseinit::skeleton poseinit::visualhull
  PRIVATE nlohmann_json::nlohmann_json ${OpenCV_LIBS} OpenMeshCore OpenMeshTools)
target_include_directories(poseinit_pipeline PRIVATE ${OpenCV_INCLUDE_DIRS})
