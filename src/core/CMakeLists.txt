# curiepend_core: the simulation (docs/style.md "Layers"). GL-free, png-free,
# FreeType-free, inih-free: the layering test (tests/cli/cli_layering.sh) checks it.
add_library(curiepend_core STATIC
  status.c
  scenario.c
  grid.c
  thermal.c
  thermal_direct.c
  magnet_field.c
  magnetization.c
  pendulum.c
  model.c
  convection.c
  state.c
  step.c
  scene.c
  run_range.c
  snapshot.c
  grid_cells.c
  sweep.c
  classify.c
  ledger.c
  map_grid.c
  map_point.c
  workers.c
  field_cache.c
)
target_include_directories(curiepend_core
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
         $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(curiepend_core SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR} ${FFTW3_INCLUDE_DIR})
target_link_libraries(curiepend_core
  PRIVATE ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY} ${FFTW3_LIBRARY}
  PUBLIC ${M_LIBRARY} Threads::Threads)
# the field kernel may use vector math (libmvec) without errno
set_source_files_properties(magnet_field.c magnetization.c PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math;-fopenmp-simd")
# the field in theta: no multiply-add contraction, so that its AVX-512 clone (with FMA)
# gives the bits of the others (field_cache.c)
set_source_files_properties(field_cache.c PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
