# libFuzzer harnesses (clang only): configure with CC=clang -DJOUNCE_FUZZ=ON; tests/fuzz/run
# builds and runs them.
file(GLOB JOUNCE_CLI_LIB_SOURCES ${PROJECT_SOURCE_DIR}/cli/*.c)
list(REMOVE_ITEM JOUNCE_CLI_LIB_SOURCES ${PROJECT_SOURCE_DIR}/cli/main.c)
foreach(h fuzz_model fuzz_args fuzz_nnm_file fuzz_road)
  add_executable(${h} ${h}.c)
  target_include_directories(${h} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${h} PRIVATE jounce_static -fsanitize=fuzzer)
endforeach()
target_sources(fuzz_args PRIVATE ${JOUNCE_CLI_LIB_SOURCES})
target_link_libraries(fuzz_args PRIVATE OpenMP::OpenMP_C)
