# One controller cycle for three fingers (tactile estimate, contact inversion, law (53), joint
# mapping; no optimizer), Google Benchmark. Figures go to docs/manipulation.md.
add_executable(manipulation_cycle_bench manipulation_cycle_bench.cpp)
target_link_libraries(manipulation_cycle_bench PRIVATE handrig::manipulation benchmark::benchmark handrig::build_options)
