# Curve skeletons of closed meshes and the data trees made from them.
# CGAL is compiled in src/mcf_skeleton.cc (about 55 s, 2.1 GB) and
# src/mesh_repair.cc (about 90 s, 3.0 GB) only.
add_library(poseinit_skeleton
  src/mcf_skeleton.cc
  src/mesh_repair.cc
  src/preconditions.cc
  src/skeleton_tree.cc
)
add_library(poseinit::skeleton ALIAS poseinit_skeleton)
target_include_directories(poseinit_skeleton PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(poseinit_skeleton
  PUBLIC poseinit::core Eigen3::Eigen
  PRIVATE CGAL::CGAL CGAL::Eigen3_support)
