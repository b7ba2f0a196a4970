# End-to-end tests of the `ident` command: run the built binary, check exit codes and outputs.
ident_add_test(test_cli SOURCES test_cli.cpp LIBS ident_model yaml-cpp)
target_compile_definitions(test_cli PRIVATE IDENT_EXE="$<TARGET_FILE:ident>")
add_dependencies(test_cli ident)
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
