# the program: command table, CLI parsing, one file per subcommand (docs/style.md "Layers")
add_executable(curiepend
  main.c
  cli.c
  run.c
  field_cmd.c
  sweep_cmd.c
  plot_cmd.c
  bench.c
  png_bench.c
  work_precision.c
  progress.c
  config_cmd.c
  preflight.c
  diff_cmd.c
  run_archive.c
  frame_writer.c
  resume_cmd.c
  render_cmd.c
  export_cmd.c
  diff_folder.c
  diff_report.c
  diff_sheet.c
)
target_include_directories(curiepend PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(curiepend PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(curiepend PRIVATE curiepend_render curiepend_io curiepend_core)
# curiepend map (docs/map.md); MPI (docs/map.md "Parallel") off by default: the program builds without it
target_sources(curiepend PRIVATE map_cmd.c map_store.c map_exec.c map_plot.c)
if(CPD_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  target_sources(curiepend PRIVATE map_mpi.c)
  target_link_libraries(curiepend PRIVATE MPI::MPI_C)
else()
  target_sources(curiepend PRIVATE map_mpi_none.c)
endif()
