# The benchmarks behind `tribodyn bench` (speed is measured here, never in tests).
add_library(tdbench STATIC td_bench.c)
target_include_directories(tdbench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tdbench PUBLIC tdcore tdrender)
