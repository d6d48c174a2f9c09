# libFuzzer targets (tests/fuzz/README): configured with -DCPD_FUZZ=ON and CC=clang; the
# whole build then carries -fsanitize=fuzzer-no-link,address,undefined (top-level
# CMakeLists.txt) and each target links -fsanitize=fuzzer.
foreach(t scenario set png csv)
  add_executable(fuzz_${t} fuzz_${t}.c)
  target_link_libraries(fuzz_${t} PRIVATE curiepend_io curiepend_core)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()
