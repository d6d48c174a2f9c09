# curiepend_render: the only folder with GL headers (docs/style.md "Layers").
# Always built (GL-free): layout, colour maps, glyph atlas, CPU batching.
# With a GL header (libgl-dev): the GL side and the recording dummy backend, so the
# batching and the GL call sequence are tested even without OSMesa; with OSMesa (and
# EGL when found): contexts that draw.
include(CheckIncludeFile)
check_include_file(GL/glcorearb.h CPD_HAVE_GL_HEADER)
set(CPD_RENDER_CPU render_layout.c render_check.c colormap.c render_text.c render_batch.c render_scene_batch.c render_overlay.c render_layer.c)
if(CPD_HAVE_GL_HEADER)
  file(GLOB CPD_SHADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.vert ${PROJECT_SOURCE_DIR}/shaders/*.frag)
  add_custom_command(
    OUTPUT ${PROJECT_BINARY_DIR}/generated/shaders_embedded.c
    COMMAND ${CMAKE_COMMAND} -DOUT=${PROJECT_BINARY_DIR}/generated/shaders_embedded.c
            -DSHADER_DIR=${PROJECT_SOURCE_DIR}/shaders -P ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
    DEPENDS ${CPD_SHADERS} ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
    COMMENT "embedding shaders")
  set(CPD_GL_SOURCES render.c render_gl.c glctx.c glctx_dummy.c ${PROJECT_BINARY_DIR}/generated/shaders_embedded.c)
  if(CPD_HAVE_OSMESA)
    list(APPEND CPD_GL_SOURCES glctx_osmesa.c)
    if(EGL_FOUND)
      list(APPEND CPD_GL_SOURCES glctx_egl.c)
    endif()
  else()
    message(STATUS "curiepend: OSMesa not found or not wanted: frames only through the dummy GL backend")
  endif()
  add_library(curiepend_render STATIC ${CPD_GL_SOURCES} ${CPD_RENDER_CPU})
else()
  message(STATUS "curiepend: no GL/glcorearb.h (libgl-dev): building without frames")
  add_library(curiepend_render STATIC render_none.c ${CPD_RENDER_CPU})
endif()
target_link_libraries(curiepend_render PUBLIC curiepend_io)
if(CPD_HAVE_OSMESA)
  target_link_libraries(curiepend_render PRIVATE PkgConfig::OSMESA)
  target_compile_definitions(curiepend_render PRIVATE CPD_HAVE_OSMESA=1)
  if(EGL_FOUND)
    target_link_libraries(curiepend_render PRIVATE PkgConfig::EGL)
    target_compile_definitions(curiepend_render PRIVATE CPD_HAVE_EGL=1)
  endif()
endif()
target_include_directories(curiepend_render
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
