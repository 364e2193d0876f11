cosearch_add_module(NAME scenarios
  SOURCES bench.cpp bench_des.cpp cli.cpp progress.cpp
  DEPS des
  LIBS Boost::program_options Threads::Threads)

add_executable(cosearch main.cpp)
target_link_libraries(cosearch PRIVATE cosearch::scenarios cosearch_warnings)
target_compile_definitions(cosearch PRIVATE COSEARCH_VERSION="${PROJECT_VERSION}"
  COSEARCH_GIT_REVISION="${COSEARCH_GIT_REVISION}")
