# grid-report: gathers score's report.json files into results.csv, results.md, fig5.svg and index.html.
add_executable(grid-report main.cpp)
target_link_libraries(grid-report PRIVATE semloc_cli)
add_dependencies(semloc_tools grid-report)
