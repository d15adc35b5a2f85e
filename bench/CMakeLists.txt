# Benchmarks print one JSON object per line; they check nothing, tests do.
add_subdirectory(protocol)
add_subdirectory(lbm)
add_subdirectory(dem)
