# The run report (issue 13): reads a finished run and its recording, writes
# OUT/report/index.html. Plots through evaluation/plots.h (gnuplot), the 3-D
# view with Debian's three.js; no DDS and no PCL.
cmap_library(cmap_report
  SOURCES run_summary.cpp robot_results.cpp elevation_panels.cpp cloud_sample.cpp figures.cpp
          scene.cpp viewer.cpp html.cpp report.cpp
  DEPS cmap_evaluation cmap_map cmap_dataset cmap_io cmap_common Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json)
