add_executable(poseinit
  app_util.cc
  poseinit.cc
  run_align.cc
  run_bench.cc
  run_body.cc
)
target_link_libraries(poseinit PRIVATE poseinit::pipeline poseinit::core CLI11::CLI11)
