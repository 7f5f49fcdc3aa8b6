# fisher-eval: Fisher vectors of a descriptors artifact through the fisher
# encoder of the library (not the encode stage), as raw float32 for
# linear_eval.py's scikit-learn check.
add_executable(fisher-eval fisher_eval.cpp)
target_link_libraries(fisher-eval PRIVATE semloc_core CLI11::CLI11)
target_compile_options(fisher-eval PRIVATE -Wall -Wextra)
add_dependencies(semloc_tools fisher-eval)
