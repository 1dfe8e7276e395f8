cmake_minimum_required(VERSION 3.18)
project(poseinit VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(POSEINIT_CORE_ONLY "Build only core and its tests (sanitizer builds)" OFF)
# libFuzzer targets of the readers (tests/fuzz, scripts/fuzz): clang, with
# POSEINIT_SANITIZE=address,undefined; builds core, visualhull and the
# targets only.
option(POSEINIT_FUZZ "Build only the fuzz targets in tests/fuzz (clang)" OFF)
set(POSEINIT_SANITIZE "" CACHE STRING "Sanitizers, e.g. address,undefined")
if(POSEINIT_SANITIZE)
  add_compile_options(-fsanitize=${POSEINIT_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${POSEINIT_SANITIZE})
endif()
if(POSEINIT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "POSEINIT_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  # Coverage for libFuzzer in every library; the targets add -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
add_compile_options(-Wall -Wextra)

# Where ../shared/data is, for tests that use it (they skip when absent).
set(POSEINIT_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data"
    CACHE PATH "Folder of the shared meshes and silhouette sets")

find_package(nlohmann_json 3.10 REQUIRED)
find_package(GTest REQUIRED)
enable_testing()
include(GoogleTest)

add_subdirectory(core)
if(POSEINIT_FUZZ)
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(OpenMesh CONFIG REQUIRED)
  find_package(Threads REQUIRED)
  find_package(tomlplusplus 3 REQUIRED)
  find_package(TinyGLTF REQUIRED)
  add_subdirectory(visualhull)
  add_subdirectory(tests/fuzz)
  return()
endif()
if(NOT POSEINIT_CORE_ONLY)
  find_package(CLI11 REQUIRED)
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  # CONFIG: without it, a FindOpenMesh module (CGAL's) may be picked up.
  find_package(OpenMesh CONFIG REQUIRED)
  find_package(Threads REQUIRED)
  # Camera TOML (anipose / Pose2Sim) and glTF meshes.
  find_package(tomlplusplus 3 REQUIRED)
  find_package(TinyGLTF REQUIRED)
  # Header-only CGAL; only skeleton/src/mcf_skeleton.cc and
  # skeleton/src/mesh_repair.cc include it.
  find_package(CGAL 5.5 REQUIRED)
  include(CGAL_Eigen3_support)  # CGAL::Eigen3_support, the MCF solver needs it
  add_subdirectory(visualhull)
  add_subdirectory(skeleton)
  add_subdirectory(pipeline)
  add_subdirectory(apps)
endif()
add_subdirectory(tests)
