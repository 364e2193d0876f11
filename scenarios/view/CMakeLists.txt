# scenarios/view: `cosearch view` and `run --view`, runs in the browser over HTTP + WebSocket
# (Boost.Beast, header-only). Reads results through analysis's views and the scenario reader
# (config); never the CLI or the benchmarks.
set(page_cpp ${CMAKE_CURRENT_BINARY_DIR}/page_html.cpp)
set(page_src ${CMAKE_CURRENT_SOURCE_DIR}/page/index.html)
add_custom_command(OUTPUT ${page_cpp}
  COMMAND ${CMAKE_COMMAND} -DIN=${page_src} -DOUT=${page_cpp}
    -DNAMESPACE=cosearch::scenarios::view -DFUNCTION=page_html
    -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
  DEPENDS ${page_src} ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
  COMMENT "embedding the view page")

cosearch_add_module(NAME view
  SOURCES episode.cpp live_feed.cpp view_server.cpp ${page_cpp}
  DEPS config des radio mission analysis
  LIBS Threads::Threads fmt::fmt)

# GCC 12 at -O1 (the sanitizer build) inlines Boost.Asio's coroutine-frame recycling allocator
# and then reports its matched operator new/delete pair as mismatched (-Wmismatched-new-delete,
# a false positive: asio's awaitable_frame_base::operator delete is the one for its new).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(view_server.cpp PROPERTIES COMPILE_OPTIONS -Wno-mismatched-new-delete)
endif()
