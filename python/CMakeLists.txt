# The Python package (-DJOUNCE_PYTHON=ON): the extension jounce._jounce over libjounce.so's
# public API, built with the library and laid out with the package's .py files in
# <build>/python/jounce, so that PYTHONPATH=<build>/python imports it and the pytest suite runs
# from ctest. `cmake --install` puts the package beside the library in
# JOUNCE_PYTHON_INSTALL_DIR (default lib/python3.X/dist-packages, on Debian's python3 path
# for the /usr/local prefix), with an RPATH from the extension to the installed library.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Debian's interpreter: the one with python3-numpy, whatever python3 comes first on PATH
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)

set(JOUNCE_PY_DIR ${PROJECT_BINARY_DIR}/python/jounce)
file(GLOB JOUNCE_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/jounce/*.py)
set(JOUNCE_PY_COPIES)
foreach(f ${JOUNCE_PY_SOURCES})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${JOUNCE_PY_DIR}/${n} COMMAND ${CMAKE_COMMAND} -E copy ${f} ${JOUNCE_PY_DIR}/${n}
                     DEPENDS ${f} VERBATIM)
  list(APPEND JOUNCE_PY_COPIES ${JOUNCE_PY_DIR}/${n})
endforeach()

Python3_add_library(jounce_python MODULE WITH_SOABI jounce/_module.c jounce/_sim.c
                    jounce/_analysis.c jounce/_forced.c jounce/_figures.c
                    ${JOUNCE_PY_COPIES})
target_include_directories(jounce_python SYSTEM PRIVATE ${Python3_NumPy_INCLUDE_DIRS})
target_compile_definitions(jounce_python PRIVATE _GNU_SOURCE)
target_compile_options(jounce_python PRIVATE ${JOUNCE_WARNINGS})
target_link_libraries(jounce_python PRIVATE jounce_shared)

include(GNUInstallDirs)
set(JOUNCE_PYTHON_INSTALL_DIR
    ${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages
    CACHE STRING "Where cmake --install puts the jounce package (relative to the prefix)")
file(RELATIVE_PATH JOUNCE_PY_TO_LIB /p/${JOUNCE_PYTHON_INSTALL_DIR}/jounce /p/${CMAKE_INSTALL_LIBDIR})
set_target_properties(jounce_python PROPERTIES OUTPUT_NAME _jounce LIBRARY_OUTPUT_DIRECTORY
                      ${JOUNCE_PY_DIR} INSTALL_RPATH "$ORIGIN/${JOUNCE_PY_TO_LIB}")
install(TARGETS jounce_python LIBRARY DESTINATION ${JOUNCE_PYTHON_INSTALL_DIR}/jounce)
install(FILES ${JOUNCE_PY_SOURCES} DESTINATION ${JOUNCE_PYTHON_INSTALL_DIR}/jounce)

# One ctest per test file, so that the summary counts them; pytest from Debian (python3-pytest).
if(JOUNCE_TESTS)
  file(GLOB JOUNCE_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(t ${JOUNCE_PY_TESTS})
    get_filename_component(n ${t} NAME_WE)
    add_test(NAME python_${n} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t})
    set_tests_properties(python_${n} PROPERTIES ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;JOUNCE_CLI=$<TARGET_FILE:jounce>;JOUNCE_BUILD_DIR=${PROJECT_BINARY_DIR};JOUNCE_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()

