# The benchmark driver and the hand-written CVODE peer. bench/run builds these in Release in
# its own build directory; the test suite only runs the driver's smoke test (a few seconds).
add_executable(jn_bench jn_bench.c cases.c)
target_include_directories(jn_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(jn_bench PRIVATE ${JOUNCE_WARNINGS})
target_link_libraries(jn_bench PRIVATE jounce_static)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/peers/plain_cvode.c)
  # No jounce layers: SUNDIALS only.
  add_executable(plain_cvode peers/plain_cvode.c)
  target_compile_options(plain_cvode PRIVATE ${JOUNCE_WARNINGS})
  target_include_directories(plain_cvode PRIVATE /usr/include/suitesparse)
  target_link_libraries(plain_cvode PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial
                        SUNDIALS::sunlinsolklu SUNDIALS::sunmatrixsparse SUNDIALS::sunmatrixdense
                        SUNDIALS::sunlinsoldense m)
endif()

# The hand-written explicit loop: no library at all.
add_executable(plain_dop853 peers/plain_dop853.c)
target_compile_options(plain_dop853 PRIVATE ${JOUNCE_WARNINGS})
target_link_libraries(plain_dop853 PRIVATE m)

if(JOUNCE_TESTS)
  add_test(NAME bench_smoke COMMAND jn_bench smoke)
endif()

# Speed of the mode analysis (issue 4): NNMs to order 9 and 15, the shooting skeleton.
add_executable(nnm_speed nnm_speed.c)
target_include_directories(nnm_speed PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(nnm_speed PRIVATE ${JOUNCE_WARNINGS})
target_link_libraries(nnm_speed PRIVATE jounce_static)
