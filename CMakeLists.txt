cmake_minimum_required(VERSION 3.18)
project(curiepend VERSION 0.1.0 LANGUAGES C)

# options
option(CPD_BUILD_TESTS "build the test suite" ON)
option(CPD_WITH_OSMESA "build the OSMesa/EGL renderer when OSMesa is found" ON)
option(CPD_WERROR "treat warnings as errors" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "build type" FORCE)
endif()
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG")

add_compile_options(-Wall -Wextra)
if(CPD_WERROR)
  add_compile_options(-Werror)
endif()
# POSIX + XSI (rename, fsync, pthreads, isatty, M_PI) under strict C11
add_compile_definitions(_XOPEN_SOURCE=700)

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)

# SuiteSparse (Debian: libsuitesparse-dev ships no pkg-config file for CHOLMOD)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
# FreeType: text of the figures (curiepend_io, src/plot.c) and of the renderer's overlays
pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)
find_library(M_LIBRARY m REQUIRED)

# ---- simulation core: no GL, no libpng (the build enforces the seam) ----
add_library(curiepend_core STATIC
  src/status.c
  src/scenario.c
  src/grid.c
  src/thermal.c
  src/thermal_direct.c
  src/magnet_field.c
  src/magnetization.c
  src/pendulum.c
  src/model.c
  src/coupled.c
  src/scene.c
  src/scene_fill.c
  src/sweep.c
  src/workers.c
)
target_include_directories(curiepend_core PUBLIC ${CMAKE_SOURCE_DIR}/include PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_include_directories(curiepend_core SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(curiepend_core PRIVATE ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY} PkgConfig::INIH PUBLIC ${M_LIBRARY} Threads::Threads)
# the field kernel may use vector math (libmvec) without errno
set_source_files_properties(src/magnet_field.c src/magnetization.c PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math;-fopenmp-simd")

# ---- files: PNG, CSV, colour maps (GL-free) ----
add_library(curiepend_io STATIC
  src/png_out.c
  src/trace_csv.c
  src/atomic_file.c
  src/colormap.c
  src/plot.c
)
target_include_directories(curiepend_io PUBLIC ${CMAKE_SOURCE_DIR}/include PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(curiepend_io PUBLIC curiepend_core PkgConfig::PNG Threads::Threads PRIVATE PkgConfig::FREETYPE)

# ---- renderer: the only place GL headers appear ----
set(CPD_HAVE_OSMESA OFF)
if(CPD_WITH_OSMESA)
  pkg_check_modules(OSMESA IMPORTED_TARGET osmesa)
  pkg_check_modules(EGL IMPORTED_TARGET egl)
  pkg_check_modules(GLES IMPORTED_TARGET opengl)
  if(OSMESA_FOUND)
    set(CPD_HAVE_OSMESA ON)
  endif()
endif()

if(CPD_HAVE_OSMESA)
  file(GLOB CPD_SHADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.vert ${CMAKE_SOURCE_DIR}/shaders/*.frag)
  add_custom_command(
    OUTPUT ${CMAKE_BINARY_DIR}/generated/shaders_embedded.c
    COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_BINARY_DIR}/generated/shaders_embedded.c
            -DSHADER_DIR=${CMAKE_SOURCE_DIR}/shaders -P ${CMAKE_SOURCE_DIR}/cmake/embed_shaders.cmake
    DEPENDS ${CPD_SHADERS} ${CMAKE_SOURCE_DIR}/cmake/embed_shaders.cmake
    COMMENT "embedding shaders")
  set(CPD_GL_SOURCES src/render.c src/render_text.c src/glctx_osmesa.c)
  if(EGL_FOUND)
    list(APPEND CPD_GL_SOURCES src/glctx_egl.c)
  endif()
  add_library(curiepend_render STATIC ${CPD_GL_SOURCES} src/glctx.c src/render_layout.c ${CMAKE_BINARY_DIR}/generated/shaders_embedded.c)
  target_include_directories(curiepend_render PUBLIC ${CMAKE_SOURCE_DIR}/include PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(curiepend_render PUBLIC curiepend_io PRIVATE PkgConfig::OSMESA PkgConfig::FREETYPE)
  if(EGL_FOUND)
    target_link_libraries(curiepend_render PRIVATE PkgConfig::EGL)
    target_compile_definitions(curiepend_render PRIVATE CPD_HAVE_EGL=1)
  endif()
  target_compile_definitions(curiepend_render PRIVATE CPD_FONT_DEFAULT="/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf")
else()
  message(STATUS "curiepend: OSMesa not found or not wanted, building without frames")
  add_library(curiepend_render STATIC src/render_none.c src/render_layout.c)
  target_include_directories(curiepend_render PUBLIC ${CMAKE_SOURCE_DIR}/include PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(curiepend_render PUBLIC curiepend_io)
endif()

# ---- the program ----
add_executable(curiepend
  src/main.c
  src/cli.c
  src/run.c
  src/field_cmd.c
  src/sweep_cmd.c
  src/plot_cmd.c
  src/bench.c
  src/progress.c
  src/config_cmd.c
)
target_include_directories(curiepend PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(curiepend PRIVATE curiepend_render curiepend_io curiepend_core)

if(CPD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
