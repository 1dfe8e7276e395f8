add_library(poseinit_visualhull
  src/camera.cc
  src/camera_check.cc
  src/camera_formats.cc
  src/camera_io.cc
  src/hull.cc
  src/mesh_gltf.cc
  src/mesh_io.cc
  src/mesh_check.cc
  src/parallel.cc
  src/noise.cc
  src/render.cc
  src/rig.cc
  src/silhouette.cc
  src/silhouette_set.cc
  src/surface.cc
  src/synthetic_human.cc
)
add_library(poseinit::visualhull ALIAS poseinit_visualhull)
target_include_directories(poseinit_visualhull PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(poseinit_visualhull
  PUBLIC poseinit::core Eigen3::Eigen
  PRIVATE ${OpenCV_LIBS} OpenMeshCore nlohmann_json::nlohmann_json Threads::Threads
          tomlplusplus::tomlplusplus TinyGLTF::TinyGLTF)
target_include_directories(poseinit_visualhull PRIVATE ${OpenCV_INCLUDE_DIRS})
