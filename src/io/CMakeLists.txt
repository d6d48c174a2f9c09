# curiepend_io: files (docs/style.md "Layers"): PNG, CSV, atomic files, plots.
add_library(curiepend_io STATIC
  png_ctx.c
  png_write.c
  png_deflate.c
  png_read.c
  png_queue.c
  image_diff.c
  tolerance.c
  csv_compare.c
  ini_compare.c
  trace_csv.c
  decimal.c
  atomic_file.c
  run_folder.c
  trace_read.c
  plot.c
  text_ft.c
  ticks.c
  scenario_ini.c
  archive.c
  archive_ring.c
  h5_journal.c
  archive_compare.c
  fault.c
  vtk_out.c
  video_pipe.c
)
target_include_directories(curiepend_io
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
         $<INSTALL_INTERFACE:include>)
target_link_libraries(curiepend_io
  PUBLIC curiepend_core PkgConfig::PNG Threads::Threads
  PRIVATE PkgConfig::DEFLATE PkgConfig::FREETYPE PkgConfig::INIH PkgConfig::HDF5)
