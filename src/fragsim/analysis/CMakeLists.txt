# Analysis of impacts (SPEC §5.4, §5.8–5.10): fragments, meridional cracks, statistics over
# realizations, fits (GSL). No file I/O: the label and fit stages read and write the artifacts.
find_package(GSL REQUIRED)
add_library(fragsim_analysis fragments.cpp cracks.cpp first_damage.cpp statistics.cpp
  fits_solver.cpp fits_binned.cpp fits_power_law_mle.cpp fits_power_law.cpp fits_combined.cpp fits_two_part.cpp
  fits_q3_weibull.cpp fits_bootstrap.cpp fits_study.cpp tradeoff.cpp)
target_include_directories(fragsim_analysis PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fragsim_analysis PUBLIC fragsim_engine PRIVATE GSL::gsl)
