cmake_minimum_required(VERSION 3.22)
project(ident VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(IDENT_BUILD_TESTS "Build the test suite" ON)
option(IDENT_BUILD_BENCH "Build the benchmarks (Google Benchmark)" ON)
option(IDENT_WERROR "Treat warnings in the project's own code as errors" ON)
option(IDENT_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; scripts/fuzz)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(orocos_kdl REQUIRED)          # no imported target: library is 'orocos-kdl'
find_package(urdfdom REQUIRED)             # urdfdom::urdfdom_model
find_package(yaml-cpp REQUIRED)            # target 'yaml-cpp' (0.7)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)

# KDL as an imported target, so the dependency graph stays explicit.
if(NOT TARGET ident_kdl)
  find_library(IDENT_KDL_LIBRARY NAMES orocos-kdl REQUIRED)
  find_path(IDENT_KDL_INCLUDE_DIR kdl/chain.hpp REQUIRED)
  add_library(ident_kdl INTERFACE)  # plain (not IMPORTED) so that the installed package can carry it
  target_link_libraries(ident_kdl INTERFACE ${IDENT_KDL_LIBRARY} Eigen3::Eigen)
  target_include_directories(ident_kdl INTERFACE $<BUILD_INTERFACE:${IDENT_KDL_INCLUDE_DIR}>)
endif()

# MuJoCo (simulation, independent dynamics check). Found directly rather than through Debian's
# mujocoConfig.cmake, which demands OpenGL development files and exports a non-existent qhull
# include directory; the simulation and checks are headless and need neither.
if(NOT TARGET ident_mujoco)
  find_library(IDENT_MUJOCO_LIBRARY NAMES mujoco REQUIRED)
  find_path(IDENT_MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
  add_library(ident_mujoco INTERFACE IMPORTED)
  target_link_libraries(ident_mujoco INTERFACE ${IDENT_MUJOCO_LIBRARY})
  target_include_directories(ident_mujoco INTERFACE ${IDENT_MUJOCO_INCLUDE_DIR})
endif()

# Warnings for the project's own targets only.
add_library(ident_warnings INTERFACE)
target_compile_options(ident_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<BOOL:${IDENT_WERROR}>:-Werror>)

add_subdirectory(libident)
add_subdirectory(apps)
add_subdirectory(examples)

# Installed package: find_package(ident) gives ident::runtime (the detector a controller links)
# and the parts below it. Ceres, MuJoCo and the CLI are not part of it.
include(CMakePackageConfigHelpers)
set(IDENT_EXPORTED ident_core ident_io ident_model ident_observe ident_runtime ident_yaml ident_kdl ident_warnings)
foreach(t IN LISTS IDENT_EXPORTED)
  string(REPLACE "ident_" "" short ${t})
  set_target_properties(${t} PROPERTIES EXPORT_NAME ${short})
endforeach()
install(TARGETS ${IDENT_EXPORTED} EXPORT identTargets ARCHIVE DESTINATION lib LIBRARY DESTINATION lib)
install(DIRECTORY libident/include/ident DESTINATION include)
install(EXPORT identTargets NAMESPACE ident:: DESTINATION lib/cmake/ident)
configure_package_config_file(cmake/identConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/identConfig.cmake INSTALL_DESTINATION lib/cmake/ident)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/identConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/identConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/identConfigVersion.cmake DESTINATION lib/cmake/ident)

if(IDENT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IDENT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(IDENT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
