add_executable(bench_engine bench_engine.cpp)
target_link_libraries(bench_engine PRIVATE fragsim_engine benchmark::benchmark)
