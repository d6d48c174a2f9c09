cmake_minimum_required(VERSION 3.18)
project(curiepend VERSION 0.1.0 LANGUAGES C)
# the one place the version is written: curiepend/version.h is generated from it
configure_file(cmake/version.h.in ${PROJECT_BINARY_DIR}/generated/include/curiepend/version.h @ONLY)

# options
option(CPD_BUILD_TESTS "build the test suite" ON)
option(CPD_WITH_OSMESA "build the OSMesa/EGL renderer when OSMesa is found" ON)
option(CPD_WERROR "treat warnings as errors" OFF)
option(CPD_FUZZ "build the libFuzzer targets in tests/fuzz (needs CC=clang; tests/fuzz/README)" OFF)
option(CPD_WITH_MPI "curiepend map over MPI ranks (Debian libopenmpi-dev)" OFF)
set(CPD_SANITIZE "" CACHE STRING "sanitizers for the whole build, e.g. address,undefined (README: Sanitizers)")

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
if(CPD_SANITIZE)
  # every error is fatal (a UBSan report fails the test); frames keep the stacks readable
  add_compile_options(-fsanitize=${CPD_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${CPD_SANITIZE})
endif()
if(CPD_FUZZ)
  # coverage for libFuzzer in every library, ASan + UBSan; the fuzz targets add -fsanitize=fuzzer
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
# POSIX + XSI (rename, fsync, pthreads, isatty, M_PI) under strict C11
add_compile_definitions(_XOPEN_SOURCE=700)

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)

# SuiteSparse (Debian: libsuitesparse-dev ships no pkg-config file for CHOLMOD)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
# FFTW (Debian: libfftw3-dev): the thermal preconditioner's azimuthal transform
find_path(FFTW3_INCLUDE_DIR fftw3.h REQUIRED)
find_library(FFTW3_LIBRARY fftw3 REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
# libdeflate (Debian: libdeflate-dev): the frames' deflate (src/io/png_deflate.c)
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)
# FreeType: text of the figures (curiepend_io, src/plot.c) and of the renderer's overlays
pkg_check_modules(FREETYPE REQUIRED IMPORTED_TARGET freetype2)
find_library(M_LIBRARY m REQUIRED)
# HDF5 C API (Debian: libhdf5-dev): the run archive DIR/run.h5 (curiepend_io, src/io/archive.c)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)

# ---- the layers, one folder and one target each (docs/style.md "Layers") ----
set(CPD_HAVE_OSMESA OFF)
if(CPD_WITH_OSMESA)
  pkg_check_modules(OSMESA IMPORTED_TARGET osmesa)
  pkg_check_modules(EGL IMPORTED_TARGET egl)
  if(OSMESA_FOUND)
    set(CPD_HAVE_OSMESA ON)
  endif()
endif()
add_subdirectory(src/core)
add_subdirectory(src/io)
add_subdirectory(src/render)
add_subdirectory(src/app)

if(CPD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CPD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# install rules, curiepend.pc and the CMake package (after every target exists)
include(cmake/install.cmake)
