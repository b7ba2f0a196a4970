# KDL as the imported target ident::kdl. Included by the build and by the installed package's
# identConfig.cmake, so that both find the library on the machine they run on: orocos_kdl's
# config file (find_package(orocos_kdl) before this) names the library but defines no target.
# Sets IDENT_KDL_FOUND.
if(TARGET ident::kdl)
  set(IDENT_KDL_FOUND TRUE)
  return()
endif()
find_library(IDENT_KDL_LIBRARY NAMES ${orocos_kdl_LIBRARIES} orocos-kdl)
find_path(IDENT_KDL_INCLUDE_DIR kdl/chain.hpp HINTS ${orocos_kdl_INCLUDE_DIRS})
if(IDENT_KDL_LIBRARY AND IDENT_KDL_INCLUDE_DIR)
  set(IDENT_KDL_FOUND TRUE)
  add_library(ident::kdl INTERFACE IMPORTED)
  target_link_libraries(ident::kdl INTERFACE ${IDENT_KDL_LIBRARY} Eigen3::Eigen)
  target_include_directories(ident::kdl INTERFACE ${IDENT_KDL_INCLUDE_DIR})
else()
  set(IDENT_KDL_FOUND FALSE)
endif()
