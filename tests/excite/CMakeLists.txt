# Excitation design (docs/excite.md): closed forms, regressors, criterion, limits, design.
ident_add_test(test_excite_fourier SOURCES test_fourier.cpp LIBS ident_excite)
ident_add_test(test_excite_regressor SOURCES test_regressor.cpp LIBS ident_excite)
ident_add_test(test_excite_design SOURCES test_design.cpp LIBS ident_excite)
