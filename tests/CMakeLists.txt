# every tests/test_*.c is one CTest test; exit 77 = skipped
file(GLOB CPD_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${CPD_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE curiepend_render curiepend_io curiepend_core)
  target_compile_definitions(${name} PRIVATE
    CPD_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    CPD_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp_${name}"
    CPD_EXE="$<TARGET_FILE:curiepend>")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endforeach()
# shell-level tests of the program (CLI, bad input, no partial output)
file(GLOB CPD_SH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli_*.sh)
foreach(sh ${CPD_SH_TESTS})
  get_filename_component(name ${sh} NAME_WE)
  add_test(NAME ${name} COMMAND bash ${sh} $<TARGET_FILE:curiepend> ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tmp_${name})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endforeach()
