# the program: command table, CLI parsing, one file per subcommand (docs/style.md "Layers")
add_executable(curiepend
  main.c
  cli.c
  run.c
  field_cmd.c
  sweep_cmd.c
  plot_cmd.c
  bench.c
  progress.c
  config_cmd.c
  preflight.c
  diff_cmd.c
  diff_folder.c
  diff_report.c
  diff_sheet.c
)
target_include_directories(curiepend PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(curiepend PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(curiepend PRIVATE curiepend_render curiepend_io curiepend_core)
