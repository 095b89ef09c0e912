cmake_minimum_required(VERSION 3.18)
project(jounce VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(JOUNCE_WERROR "Treat warnings as errors" OFF)
option(JOUNCE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(JOUNCE_TESTS "Build the tests" ON)
option(JOUNCE_BENCH "Build the benchmark driver (bench/)" ON)

find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode arkode nvecserial sunlinsolklu
             sunmatrixsparse sunmatrixdense sunlinsoldense sunnonlinsolfixedpoint)
find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
find_library(LAPACKE_LIB lapacke REQUIRED)
find_package(LAPACK REQUIRED)

add_compile_definitions(_POSIX_C_SOURCE=200809L JOUNCE_VERSION="${PROJECT_VERSION}")
set(JOUNCE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(JOUNCE_WERROR)
  list(APPEND JOUNCE_WARNINGS -Werror)
endif()
option(JOUNCE_FUZZ "Build the libFuzzer harnesses (clang)" OFF)
if(JOUNCE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
option(JOUNCE_TSAN "Build with ThreadSanitizer" OFF)
if(JOUNCE_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(JOUNCE_SANITIZE)
  # -O1 as AddressSanitizer's documentation advises: it keeps every check and the stack traces
  # readable, and runs the suite about twice as fast as -O0 (CI's budget is 15 minutes). At -O1
  # GCC's format-truncation check loses the loop bounds (snprintf "k%d" for p <= 9 in a 4-byte
  # buffer) and warns where the -O2 -Werror build, which keeps the check, proves the fit.
  add_compile_options(-O1 -Wno-format-truncation -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

file(GLOB JOUNCE_LIB_SOURCES CONFIGURE_DEPENDS
     core/*.c switching/*.c models/*.c analysis/*.c)
set(JOUNCE_DEPS SUNDIALS::cvode SUNDIALS::arkode SUNDIALS::nvecserial SUNDIALS::sunlinsolklu
    SUNDIALS::sunmatrixsparse SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
    SUNDIALS::sunnonlinsolfixedpoint PkgConfig::INIH PkgConfig::CJSON ${CMAKE_DL_LIBS} m)
# LAPACK is not linked: core/lapack.c loads liblapacke.so.3 when an analysis first needs it,
# so that a simulation never loads or initialises LAPACK/OpenBLAS (start-up, ulimit -v).
# The headers are still needed; tests that call LAPACK themselves link it (tests/).

# One set of objects, two libraries: static for the program and the tests, shared for users.
add_library(jounce_obj OBJECT ${JOUNCE_LIB_SOURCES})
# Hidden by default: only what include/jounce/*.h marks JN_API leaves libjounce.so, so the
# helpers shared between core/, switching/, models/ and analysis/ are not an interface.
set_target_properties(jounce_obj PROPERTIES POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET hidden)
target_include_directories(jounce_obj PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}
                           /usr/include/suitesparse)
target_compile_options(jounce_obj PRIVATE ${JOUNCE_WARNINGS})
target_link_libraries(jounce_obj PUBLIC ${JOUNCE_DEPS})

add_library(jounce_static STATIC $<TARGET_OBJECTS:jounce_obj>)
add_library(jounce_shared SHARED $<TARGET_OBJECTS:jounce_obj>)
foreach(t jounce_static jounce_shared)
  set_target_properties(${t} PROPERTIES OUTPUT_NAME jounce)
  target_include_directories(${t} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                             $<INSTALL_INTERFACE:include>)
endforeach()
# The public headers include only the C library's, so the shared library keeps its
# dependencies private: a downstream program needs nothing but libjounce.so.
target_link_libraries(jounce_static PUBLIC ${JOUNCE_DEPS})
target_link_libraries(jounce_shared PRIVATE ${JOUNCE_DEPS})
set_target_properties(jounce_shared PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0
                                               EXPORT_NAME jounce)

# The program's start-up: every shared library costs the dynamic loader its mapping, its
# symbol look-ups and its relocations, which every command pays (`jounce version` 1.50 M
# instructions with SUNDIALS, KLU and inih shared, 0.25 M with them static; bench/README.md).
# So the program links the static archives Debian's -dev packages ship (the same code as the
# shared libraries); libjounce.so, the tests and python/ keep the shared ones.
option(JOUNCE_STATIC_DEPS "Link the jounce program against static SUNDIALS, KLU, inih, libgomp"
       ON)
set(JOUNCE_PROGRAM_LIB jounce_static)
if(JOUNCE_STATIC_DEPS)
  set(JOUNCE_ARCHIVES)
  foreach(a sundials_cvode sundials_arkode sundials_sunlinsolklu sundials_sunmatrixsparse
            sundials_sunlinsoldense sundials_sunmatrixdense sundials_sunnonlinsolfixedpoint
            sundials_nvecserial klu amd colamd btf suitesparseconfig inih)
    find_library(JOUNCE_ARCHIVE_${a} lib${a}.a)
    if(NOT JOUNCE_ARCHIVE_${a})
      message(FATAL_ERROR "lib${a}.a not found (scripts/setup-deps; or -DJOUNCE_STATIC_DEPS=OFF)")
    endif()
    list(APPEND JOUNCE_ARCHIVES ${JOUNCE_ARCHIVE_${a}})
  endforeach()
  # the same objects as libjounce.a, an archive of the program's own so that it does not
  # inherit libjounce.a's shared dependencies (cJSON has no archive in Debian: it stays shared)
  add_library(jounce_program STATIC $<TARGET_OBJECTS:jounce_obj>)
  target_include_directories(jounce_program PUBLIC ${PROJECT_SOURCE_DIR}/include)
  target_link_libraries(jounce_program PUBLIC ${JOUNCE_ARCHIVES} PkgConfig::CJSON
                        ${CMAKE_DL_LIBS} m)
  set(JOUNCE_PROGRAM_LIB jounce_program)
endif()

file(GLOB JOUNCE_CLI_SOURCES CONFIGURE_DEPENDS cli/*.c)
add_executable(jounce ${JOUNCE_CLI_SOURCES})
target_include_directories(jounce PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(jounce PRIVATE ${JOUNCE_WARNINGS})
target_link_libraries(jounce PRIVATE ${JOUNCE_PROGRAM_LIB})
# The sweep runs its cases on OpenMP threads and, with JOUNCE_MPI, over MPI ranks. GCC's
# runtime is linked static too where it is there (libgomp.a, GCC's own package): the program
# exports none of its symbols, so an OpenMP library that LAPACK may load later keeps its own.
find_package(OpenMP REQUIRED COMPONENTS C)
set(JOUNCE_GOMP_ARCHIVE)
# (not with JOUNCE_MPI: the MPI module's OpenMP threads and the program's must be one runtime)
if(JOUNCE_STATIC_DEPS AND NOT JOUNCE_MPI AND CMAKE_C_COMPILER_ID STREQUAL "GNU")
  execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libgomp.a
                  OUTPUT_VARIABLE JOUNCE_GOMP_ARCHIVE OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT IS_ABSOLUTE "${JOUNCE_GOMP_ARCHIVE}" OR NOT EXISTS "${JOUNCE_GOMP_ARCHIVE}")
    set(JOUNCE_GOMP_ARCHIVE)
  endif()
endif()
if(JOUNCE_GOMP_ARCHIVE)
  find_package(Threads REQUIRED)
  target_compile_options(jounce PRIVATE ${OpenMP_C_FLAGS})
  target_link_libraries(jounce PRIVATE ${JOUNCE_GOMP_ARCHIVE} Threads::Threads)
else()
  target_link_libraries(jounce PRIVATE OpenMP::OpenMP_C)
endif()
option(JOUNCE_MPI "Build jounce sweep with MPI (Debian's OpenMPI)" OFF)
if(JOUNCE_MPI)
  # libmpi and its seven libraries in a module of their own, jounce-mpi.so beside the program,
  # loaded only by a sweep under mpirun (cli/sweep_mpi.h)
  find_package(MPI REQUIRED COMPONENTS C)
  include(GNUInstallDirs)
  add_library(jounce_mpi MODULE cli/mpi/distribute.c)
  set_target_properties(jounce_mpi PROPERTIES PREFIX "" OUTPUT_NAME jounce-mpi
                        LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR} C_VISIBILITY_PRESET hidden)
  target_include_directories(jounce_mpi PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/include)
  target_compile_options(jounce_mpi PRIVATE ${JOUNCE_WARNINGS})
  target_link_libraries(jounce_mpi PRIVATE MPI::MPI_C OpenMP::OpenMP_C)
  file(RELATIVE_PATH JOUNCE_MPI_MODULE ${CMAKE_INSTALL_FULL_BINDIR}
       ${CMAKE_INSTALL_FULL_LIBDIR}/jounce/jounce-mpi.so)
  target_compile_definitions(jounce PRIVATE JOUNCE_HAVE_MPI=1
                                            JOUNCE_MPI_MODULE="${JOUNCE_MPI_MODULE}")
  target_link_libraries(jounce PRIVATE ${CMAKE_DL_LIBS})
  add_dependencies(jounce jounce_mpi)
  install(TARGETS jounce_mpi LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/jounce)
endif()

# Install: the program, both libraries, the headers, a pkg-config file and a CMake package
# (find_package(jounce) gives jounce::jounce, the shared library).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS jounce jounce_static)
install(TARGETS jounce_shared EXPORT jounceTargets)
install(DIRECTORY include/jounce DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(JOUNCE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/jounce)
install(EXPORT jounceTargets NAMESPACE jounce:: DESTINATION ${JOUNCE_CMAKE_DIR})
configure_package_config_file(cmake/jounceConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/jounceConfig.cmake
                              INSTALL_DESTINATION ${JOUNCE_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/jounceConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/jounceConfig.cmake
              ${PROJECT_BINARY_DIR}/jounceConfigVersion.cmake DESTINATION ${JOUNCE_CMAKE_DIR})
configure_file(cmake/jounce.pc.in ${PROJECT_BINARY_DIR}/jounce.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/jounce.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# Documentation: `man` writes jounce.1 from the --help texts (help2man, scripts/make-man),
# `docs` the API reference from the public headers (Doxygen) into docs/api of the build tree.
# Neither tool is needed to configure or to build anything else.
find_program(HELP2MAN help2man)
if(HELP2MAN)
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/jounce.1
                     COMMAND ${CMAKE_COMMAND} -E env HELP2MAN=${HELP2MAN}
                             ${PROJECT_SOURCE_DIR}/scripts/make-man $<TARGET_FILE:jounce>
                             ${PROJECT_BINARY_DIR}/jounce.1
                     DEPENDS jounce ${PROJECT_SOURCE_DIR}/scripts/make-man
                     COMMENT "jounce.1 from jounce --help and every jounce CMD --help" VERBATIM)
  add_custom_target(man DEPENDS ${PROJECT_BINARY_DIR}/jounce.1)
else()
  add_custom_target(man COMMAND ${CMAKE_COMMAND} -E echo "man: help2man not found (scripts/setup-deps installs it)"
                        COMMAND ${CMAKE_COMMAND} -E false)
endif()
install(FILES ${PROJECT_BINARY_DIR}/jounce.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 OPTIONAL)
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(JOUNCE_API_DIR ${PROJECT_BINARY_DIR}/docs/api)
  configure_file(docs/Doxyfile.in ${PROJECT_BINARY_DIR}/Doxyfile @ONLY)
  file(GLOB JOUNCE_PUBLIC_HEADERS CONFIGURE_DEPENDS include/jounce/*.h)
  add_custom_command(OUTPUT ${JOUNCE_API_DIR}/html/index.html
                     COMMAND ${CMAKE_COMMAND} -E make_directory ${JOUNCE_API_DIR}
                     COMMAND Doxygen::doxygen ${PROJECT_BINARY_DIR}/Doxyfile
                     DEPENDS ${JOUNCE_PUBLIC_HEADERS} ${PROJECT_BINARY_DIR}/Doxyfile
                     WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
                     COMMENT "API reference from include/jounce: docs/api/html/index.html" VERBATIM)
  add_custom_target(docs DEPENDS ${JOUNCE_API_DIR}/html/index.html)
else()
  add_custom_target(docs COMMAND ${CMAKE_COMMAND} -E echo "docs: doxygen not found (scripts/setup-deps installs it)"
                         COMMAND ${CMAKE_COMMAND} -E false)
endif()

if(JOUNCE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(JOUNCE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(JOUNCE_BENCH)
  add_subdirectory(bench)
endif()
option(JOUNCE_PYTHON "Build and install the Python package jounce (python/, docs/python.md)" OFF)
if(JOUNCE_PYTHON)
  add_subdirectory(python)
endif()
