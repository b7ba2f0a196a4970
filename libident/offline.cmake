# ident_offline: the offline runs over recorded logs. The observers over a whole Log
# (observe/observer_run), friction regions, deadband and breakaway events (observe/regions), and
# the detector's offline side (runtime/detector_config: detector.yaml, replay of a log, thresholds
# from collision-free logs). Depends on io and runtime (ident_yaml privately); no Ceres. The fit and
# the apps build on it.
add_library(ident_offline
  src/observe/observer_run.cpp
  src/observe/regions.cpp
  src/runtime/detector_config.cpp
)
target_sources(ident_offline PUBLIC FILE_SET HEADERS BASE_DIRS include FILES
  include/ident/observe/observer_run.hpp
  include/ident/observe/regions.hpp
  include/ident/runtime/detector_config.hpp)
target_link_libraries(ident_offline PUBLIC ident_runtime ident_observe ident_io
  PRIVATE ident_parallel ident_yaml fmt::fmt ident_warnings)
add_library(ident::offline ALIAS ident_offline)
