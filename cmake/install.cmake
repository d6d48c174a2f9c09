# Install like a library: the program, the three static libraries (curiepend::core, ::io,
# ::render), the public headers with the generated version.h, a pkg-config file
# (curiepend.pc) and an exported CMake package (find_package(curiepend)).
# Included last by the top-level CMakeLists.txt, once every target exists.
#
# Shaders are embedded into curiepend_render at build time: nothing to install. The font
# (DejaVu Sans) comes from Debian's fonts-dejavu-core; the program passes its path (run --font);
# nothing of it is installed here.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(CPD_INSTALL_LIBS curiepend_core curiepend_io curiepend_render)
set(CPD_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/curiepend)
set_target_properties(curiepend_core PROPERTIES EXPORT_NAME core)
set_target_properties(curiepend_io PROPERTIES EXPORT_NAME io)
set_target_properties(curiepend_render PROPERTIES EXPORT_NAME render)

# The libraries are static, so a consumer links their dependencies too. Walk their link
# interfaces once: an absolute library path (find_library) is kept for the build and becomes
# its plain name in the installed interface (relocatable, found on the linker's path);
# PkgConfig::X becomes PkgConfig::curiepend_X, which the package config recreates with
# pkg_check_modules (a prefix of its own, so the consumer's PNG_* variables are untouched).
# The same walk collects curiepend.pc's Requires and Libs.
set(cpd_pc_requires "")
set(cpd_pc_libs "")
set(cpd_cfg_pkg "")  # PREFIX=module pairs for the package config
set(cpd_cfg_libs "") # plain library names the package config checks
foreach(lib ${CPD_INSTALL_LIBS})
  get_target_property(items ${lib} INTERFACE_LINK_LIBRARIES)
  if(NOT items)
    continue()
  endif()
  set(rewritten "")
  foreach(it IN LISTS items)
    set(inner "${it}")
    set(link_only OFF)
    if(inner MATCHES "^\\$<LINK_ONLY:(.*)>$")
      set(inner "${CMAKE_MATCH_1}")
      set(link_only ON)
    endif()
    if(inner MATCHES "^\\$<BUILD_INTERFACE:")
      # already split by its owner (or by an earlier pass)
    elseif(IS_ABSOLUTE "${inner}" AND inner MATCHES "/lib([^/]+)\\.(so|a)(\\.[0-9.]+)?$")
      set(name ${CMAKE_MATCH_1})
      list(APPEND cpd_pc_libs "-l${name}")
      list(APPEND cpd_cfg_libs ${name})
      set(inner "$<BUILD_INTERFACE:${inner}>$<INSTALL_INTERFACE:${name}>")
    elseif(inner MATCHES "^PkgConfig::(.+)$")
      set(p ${CMAKE_MATCH_1})
      if(NOT ${p}_MODULE_NAME)
        message(FATAL_ERROR "install: ${lib} links ${inner}, but ${p}_MODULE_NAME is unknown")
      endif()
      list(APPEND cpd_pc_requires ${${p}_MODULE_NAME})
      list(APPEND cpd_cfg_pkg "${p}=${${p}_MODULE_NAME}")
      set(inner "$<BUILD_INTERFACE:${inner}>$<INSTALL_INTERFACE:PkgConfig::curiepend_${p}>")
    elseif(inner STREQUAL "Threads::Threads")
      list(APPEND cpd_pc_libs "-pthread")
    elseif(TARGET "${inner}" AND inner MATCHES "^curiepend_")
      # one of the three libraries: exported with them
    elseif(inner MATCHES "^-l" OR inner MATCHES "^[A-Za-z0-9_+.-]+$")
      list(APPEND cpd_pc_libs "${inner}")
      string(REGEX REPLACE "^-l" "" name "${inner}")
      list(APPEND cpd_cfg_libs ${name})
    else()
      message(FATAL_ERROR "install: ${lib} links '${inner}': teach cmake/install.cmake how to "
                          "export it (curiepend.pc and curiependConfig.cmake)")
    endif()
    if(link_only)
      set(inner "$<LINK_ONLY:${inner}>")
    endif()
    list(APPEND rewritten "${inner}")
  endforeach()
  set_target_properties(${lib} PROPERTIES INTERFACE_LINK_LIBRARIES "${rewritten}")
endforeach()
foreach(v cpd_pc_requires cpd_pc_libs cpd_cfg_pkg cpd_cfg_libs)
  list(REMOVE_DUPLICATES ${v})
endforeach()
# a sanitized build's archives need the sanitizer runtimes in every program that links them
if(CPD_SANITIZE)
  target_link_options(curiepend_core INTERFACE -fsanitize=${CPD_SANITIZE})
  list(APPEND cpd_pc_libs "-fsanitize=${CPD_SANITIZE}")
endif()
list(JOIN cpd_pc_requires " " CPD_PC_REQUIRES)
list(JOIN cpd_pc_libs " " CPD_PC_LIBS)

install(TARGETS curiepend RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${CPD_INSTALL_LIBS} EXPORT curiependTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/curiepend DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_BINARY_DIR}/generated/include/curiepend/version.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/curiepend)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/docs/model.md
  ${PROJECT_SOURCE_DIR}/docs/style.md ${PROJECT_SOURCE_DIR}/docs/testing.md
  DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/media/scenarios DESTINATION ${CMAKE_INSTALL_DATADIR}/curiepend)

# pkg-config: relocatable (prefix from the .pc file's own place)
file(RELATIVE_PATH CPD_PC_TO_PREFIX "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
string(REGEX REPLACE "/$" "" CPD_PC_TO_PREFIX "${CPD_PC_TO_PREFIX}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/curiepend.pc.in ${PROJECT_BINARY_DIR}/generated/curiepend.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/generated/curiepend.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# CMake package
install(EXPORT curiependTargets NAMESPACE curiepend:: DESTINATION ${CPD_CMAKEDIR})
set(CPD_CFG_PKG "${cpd_cfg_pkg}")
set(CPD_CFG_LIBS "${cpd_cfg_libs}")
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/curiependConfig.cmake.in
  ${PROJECT_BINARY_DIR}/generated/curiependConfig.cmake INSTALL_DESTINATION ${CPD_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/generated/curiependConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/generated/curiependConfig.cmake
  ${PROJECT_BINARY_DIR}/generated/curiependConfigVersion.cmake DESTINATION ${CPD_CMAKEDIR})
