find_package(Catch2 2 REQUIRED)
include(Catch)

# Tests find shipped models and datasets through IDENT_SOURCE_DIR; real recordings through
# IDENT_SHARED_DATA (../shared/data beside the project root), skipped when absent.
get_filename_component(IDENT_SHARED_DATA_DEFAULT "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
set(IDENT_SHARED_DATA "${IDENT_SHARED_DATA_DEFAULT}" CACHE PATH "Real robot recordings (optional)")

function(ident_add_test name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_LIBS} Catch2::Catch2WithMain ident_warnings)
  target_compile_definitions(${name} PRIVATE
    IDENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    IDENT_SHARED_DATA="${IDENT_SHARED_DATA}"
    IDENT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  catch_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

add_subdirectory(support)
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(model)
add_subdirectory(sim)
add_subdirectory(observe)
add_subdirectory(fit)
add_subdirectory(runtime)
add_subdirectory(cli)
add_subdirectory(install)
add_subdirectory(report)
add_subdirectory(payload)
add_subdirectory(corpus)
add_subdirectory(excite)
add_subdirectory(dynamics)
add_subdirectory(parallel)

# catch_discover_tests cuts a test name at ';' (a CMake list separator): the cut name matches no
# Catch test case and ctest reports it passed without running it. A name starting with '-' is read
# by Catch as an option. Keep names free of both.
add_test(NAME catch_test_names_are_ctest_safe
         COMMAND bash -c "! grep -rnE 'TEST_CASE\\(\"([^\"]*;|-)' '${PROJECT_SOURCE_DIR}/tests'")
