ident_add_test(test_core SOURCES test_atomic_file.cpp test_memory.cpp LIBS ident_core ident_parallel)
ident_add_test(test_strict_yaml SOURCES test_strict_yaml.cpp LIBS ident_yaml)
