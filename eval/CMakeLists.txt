# The evaluation's measures (docs/evaluation.md): pure functions over tracks, stamps and
# pictures, so each is unit-tested on synthetic data with known answers.
add_library(panoview_eval STATIC src/measures.cpp)
add_library(panoview::eval ALIAS panoview_eval)
target_include_directories(panoview_eval PUBLIC include)
target_link_libraries(panoview_eval PUBLIC panoview::core)
