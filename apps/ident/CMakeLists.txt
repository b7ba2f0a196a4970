# The `ident` command: one file per subcommand; CLI11 only in main.cpp.
add_executable(ident main.cpp inspect.cpp simulate.cpp friction.cpp detect.cpp payload.cpp validate.cpp dynamics.cpp excite.cpp calibrate.cpp notes.cpp)
target_link_libraries(ident PRIVATE ident_dynamics ident_excite ident_payload ident_payload_io ident_report ident_offline ident_runtime ident_fit ident_sim ident_model ident_io ident_parallel CLI11::CLI11 fmt::fmt ident_warnings)
target_compile_definitions(ident PRIVATE IDENT_VERSION="${PROJECT_VERSION}")
install(TARGETS ident RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
