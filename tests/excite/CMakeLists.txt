# Excitation design (docs/excite.md): closed forms, regressors, criterion, limits, design.
ident_add_test(test_excite_fourier SOURCES test_fourier.cpp LIBS ident_excite)
ident_add_test(test_excite_regressor SOURCES test_regressor.cpp LIBS ident_excite ident_dynamics)
ident_add_test(test_excite_design SOURCES test_design.cpp LIBS ident_excite)
# `ident excite` end to end through run_excite (apps/ident/excite.cpp, without CLI11).
ident_add_test(test_excite_app SOURCES test_excite_app.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../../apps/ident/excite.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/../../apps/ident/notes.cpp
  LIBS ident_excite ident_io fmt::fmt)
target_include_directories(test_excite_app PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../apps/ident)
