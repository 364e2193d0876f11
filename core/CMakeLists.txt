# core: header-only definitions that des and learning share (the random engine and its
# named streams, the assert macro, a configuration problem), so that learning, which may not
# use des, still has one definition of each. Includes nothing of ours; every layer may use it.
add_library(cosearch_core INTERFACE)
add_library(cosearch::core ALIAS cosearch_core)
target_include_directories(cosearch_core INTERFACE ${PROJECT_SOURCE_DIR})
