# End-to-end tests of the `ident` command: run the built binary, check exit codes and outputs.
ident_add_test(test_cli SOURCES test_cli.cpp LIBS ident_model yaml-cpp)
target_compile_definitions(test_cli PRIVATE IDENT_EXE="$<TARGET_FILE:ident>")
add_dependencies(test_cli ident)
# ident calibrate: one folder, inputs by content, complete or absent.
ident_add_test(test_cli_calibrate SOURCES test_calibrate.cpp LIBS yaml-cpp fmt::fmt)
target_compile_definitions(test_cli_calibrate PRIVATE IDENT_EXE="$<TARGET_FILE:ident>")
add_dependencies(test_cli_calibrate ident)
# Fitted vs held-out logs by file identity and content; friction.yaml's robot against --robot.
ident_add_test(test_cli_validate_inputs SOURCES test_validate_inputs.cpp LIBS yaml-cpp)
target_compile_definitions(test_cli_validate_inputs PRIVATE IDENT_EXE="$<TARGET_FILE:ident>")
add_dependencies(test_cli_validate_inputs ident)
# The vocabulary helpers of apps/ident/usage.hpp (header only, no CLI11).
ident_add_test(test_usage SOURCES test_usage.cpp LIBS fmt::fmt)
target_include_directories(test_usage PRIVATE ${PROJECT_SOURCE_DIR}/apps/ident)
# Same inputs -> byte-identical outputs (also for any --threads); SIGINT/SIGTERM at several
# moments -> all outputs or none.
foreach(t test_cli_determinism test_cli_interrupt test_cli_threads)
  string(REPLACE "test_cli_" "test_" src ${t})
  ident_add_test(${t} SOURCES ${src}.cpp)
  target_compile_definitions(${t} PRIVATE IDENT_EXE="$<TARGET_FILE:ident>")
  add_dependencies(${t} ident)
endforeach()
# docs/cli.md must be the binary's --help word for word (regenerate with scripts/cli-doc).
add_test(NAME cli_doc_matches_help COMMAND ${PROJECT_SOURCE_DIR}/scripts/cli-doc --check --ident $<TARGET_FILE:ident>)
# docs/guide.md's marked console blocks must be what the binary prints (scripts/guide-doc).
add_test(NAME guide_doc_matches_binary COMMAND ${PROJECT_SOURCE_DIR}/scripts/guide-doc --check --ident $<TARGET_FILE:ident>)
# The progress line on a terminal (a pseudo-terminal) and nothing of it elsewhere.
ident_add_test(test_cli_progress SOURCES test_progress.cpp)
target_compile_definitions(test_cli_progress PRIVATE IDENT_EXE="$<TARGET_FILE:ident>")
find_library(IDENT_UTIL_LIBRARY util)  # openpty: in libc from glibc 2.34, libutil before
if(IDENT_UTIL_LIBRARY)
  target_link_libraries(test_cli_progress PRIVATE ${IDENT_UTIL_LIBRARY})
endif()
add_dependencies(test_cli_progress ident)
