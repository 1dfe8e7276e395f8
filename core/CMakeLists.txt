add_library(poseinit_core
  src/alignment.cc
  src/alignment_check.cc
  src/body_model.cc
  src/json_io.cc
  src/random_tree.cc
  src/weighted_tree.cc
)
add_library(poseinit::core ALIAS poseinit_core)
target_include_directories(poseinit_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# The JSON library stays private: the public headers speak std::string.
target_link_libraries(poseinit_core PRIVATE nlohmann_json::nlohmann_json)
