# Tests, one folder per layer (docs/testing.md): tests/core link only the core library.
# Every tests/<layer>/test_*.c is one CTest test; exit 77 = skipped (only where the
# test's precondition, e.g. OSMesa, is absent: never after a successful probe).
set(CPD_TEST_SUPPORT ${CMAKE_CURRENT_SOURCE_DIR}/support)
# Timeouts match the tests: every C test takes under ~7 s here (Release, 2 busy cores), so a
# hung one fails in a minute; the shell tests include kill campaigns of minutes. Raise both
# for slow builds (sanitizers, valgrind): -DCPD_TEST_TIMEOUT_S=300 -DCPD_CLI_TEST_TIMEOUT_S=900.
if(CPD_SANITIZE)
  set(cpd_timeouts 300 900) # ASan/UBSan run the tests ~3-10x slower
else()
  set(cpd_timeouts 60 300)
endif()
list(GET cpd_timeouts 0 cpd_t0)
list(GET cpd_timeouts 1 cpd_t1)
set(CPD_TEST_TIMEOUT_S ${cpd_t0} CACHE STRING "timeout of each C test [s]")
set(CPD_CLI_TEST_TIMEOUT_S ${cpd_t1} CACHE STRING "timeout of each shell test [s]")
# fixtures shared by the tests (the synthetic scene); depends on the core only
add_library(cpd_test_support STATIC support/scene_fixture.c support/grid_images.c)
target_include_directories(cpd_test_support PUBLIC ${CPD_TEST_SUPPORT})
target_link_libraries(cpd_test_support PUBLIC curiepend_core)
function(cpd_add_c_tests layer libs)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/test_*.c)
  foreach(src ${srcs})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CPD_TEST_SUPPORT} ${ARGN})
    target_link_libraries(${name} PRIVATE ${libs} cpd_test_support)
    target_compile_definitions(${name} PRIVATE
      CPD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      CPD_TEST_DATA="${CPD_TEST_SUPPORT}/data"
      CPD_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp_${name}"
      CPD_EXE="$<TARGET_FILE:curiepend>")
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT ${CPD_TEST_TIMEOUT_S} LABELS ${layer})
  endforeach()
endfunction()
cpd_add_c_tests(core curiepend_core)
cpd_add_c_tests(io "curiepend_io;curiepend_core")
cpd_add_c_tests(render "curiepend_render;curiepend_io;curiepend_core" ${PROJECT_SOURCE_DIR}/src/render)

# shell-level tests of the program (CLI, bad input, no partial output)
file(GLOB CPD_SH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_*.sh)
foreach(sh ${CPD_SH_TESTS})
  get_filename_component(name ${sh} NAME_WE)
  add_test(NAME ${name} COMMAND bash ${sh} $<TARGET_FILE:curiepend> ${CPD_TEST_SUPPORT} ${CMAKE_CURRENT_BINARY_DIR}/tmp_${name})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT ${CPD_CLI_TEST_TIMEOUT_S} LABELS cli)
endforeach()
# cli_no_osmesa configures and builds a second tree (libraries + two render tests): ~60 s
# alone, several minutes on the shared two cores
if(TEST cli_no_osmesa)
  set_tests_properties(cli_no_osmesa PROPERTIES TIMEOUT 900)
endif()

# sanitizer builds (-DCPD_SANITIZE=...): the leaks inside libOSMesa/llvmpipe are suppressed by
# the shipped list; every other report fails the test
if(CPD_SANITIZE)
  get_property(cpd_all_tests DIRECTORY PROPERTY TESTS)
  set_property(TEST ${cpd_all_tests} APPEND PROPERTY ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${CPD_TEST_SUPPORT}/lsan.supp:print_suppressions=0"
    "ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:strict_string_checks=1"
    "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endif()
