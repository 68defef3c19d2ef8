# The run report (src/report). The browser test runs build/bin/cmap and
# Chromium; the others are unit tests of the report's pieces.
cmap_test(report_run_summary_test run_summary_test.cpp DEPS cmap_report)
cmap_test(report_robot_results_test robot_results_test.cpp DEPS cmap_report)
cmap_test(report_elevation_panels_test elevation_panels_test.cpp DEPS cmap_report cmap_map)
cmap_test(report_cloud_sample_test cloud_sample_test.cpp DEPS cmap_report cmap_map)
cmap_test(report_html_test html_test.cpp DEPS cmap_report)
cmap_test(report_browser_test report_browser_test.cpp DEPS cmap_simulation)
add_dependencies(report_browser_test cmap)
