# The bad-input corpus: cases.txt lists every input file with the message it must produce; each
# row becomes a ctest case that runs the library and the `ident` binary (tag [corpus]).
ident_add_test(test_corpus SOURCES test_corpus.cpp LIBS ident_io ident_model ident_observe ident_payload_io ident_runtime ident_offline)
target_compile_definitions(test_corpus PRIVATE IDENT_EXE="$<TARGET_FILE:ident>")
add_dependencies(test_corpus ident)
# The cases are discovered after linking (catch_discover_tests), and rows for subcommands that
# `ident --help` does not list yet are left out: relink, and so rediscover, whenever ident or the
# table changes.
set_property(TARGET test_corpus APPEND PROPERTY LINK_DEPENDS
  $<TARGET_FILE:ident> ${CMAKE_CURRENT_SOURCE_DIR}/cases.txt)
