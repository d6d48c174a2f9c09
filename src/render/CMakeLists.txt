# curiepend_render: the only folder with GL headers (docs/style.md "Layers").
if(CPD_HAVE_OSMESA)
  file(GLOB CPD_SHADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.vert ${PROJECT_SOURCE_DIR}/shaders/*.frag)
  add_custom_command(
    OUTPUT ${PROJECT_BINARY_DIR}/generated/shaders_embedded.c
    COMMAND ${CMAKE_COMMAND} -DOUT=${PROJECT_BINARY_DIR}/generated/shaders_embedded.c
            -DSHADER_DIR=${PROJECT_SOURCE_DIR}/shaders -P ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
    DEPENDS ${CPD_SHADERS} ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
    COMMENT "embedding shaders")
  set(CPD_GL_SOURCES render.c render_text.c glctx_osmesa.c)
  if(EGL_FOUND)
    list(APPEND CPD_GL_SOURCES glctx_egl.c)
  endif()
  add_library(curiepend_render STATIC ${CPD_GL_SOURCES} glctx.c render_layout.c render_check.c colormap.c
    ${PROJECT_BINARY_DIR}/generated/shaders_embedded.c)
  target_link_libraries(curiepend_render PUBLIC curiepend_io PRIVATE PkgConfig::OSMESA PkgConfig::FREETYPE)
  if(EGL_FOUND)
    target_link_libraries(curiepend_render PRIVATE PkgConfig::EGL)
    target_compile_definitions(curiepend_render PRIVATE CPD_HAVE_EGL=1)
  endif()
  target_compile_definitions(curiepend_render PRIVATE CPD_FONT_DEFAULT="/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf")
else()
  message(STATUS "curiepend: OSMesa not found or not wanted, building without frames")
  add_library(curiepend_render STATIC render_none.c render_layout.c render_check.c colormap.c)
  target_link_libraries(curiepend_render PUBLIC curiepend_io)
endif()
target_include_directories(curiepend_render
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
