# The physics library: no terminal I/O, no globals, re-entrant.
add_library(tdcore STATIC
  td_status.c
  td_params.c
  td_preset.c
  td_atomic.c
  td_gear.c
  td_mesh.c
  td_pwgrid.c
  td_cycle.c
  td_dynamics.c
  td_stepper.c
  td_analysis.c
  td_rheology.c
  td_ehl.c
  td_ehl_grid.c
  td_ehl_start.c
  td_ehl_sensitivity.c
  td_ehl_newton.c
  td_ehl_krylov.c
  td_film_formulas.c
  td_film.c
  td_film_build.c
  td_film_cache.c
  td_study_cache.c
  td_pipeline.c
  td_study.c
  td_sweep.c
  td_map.c
  td_map_pack.c
  td_sweep_param.c
  td_sweep_csv.c
  td_sweep_compare.c
  td_basin.c
  td_spectrum.c
  td_lyapunov.c
)
target_include_directories(tdcore PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# sweeps and basins run their independent integrations on all cores (gcc's
# libgomp; LLVM's libomp in the tsan preset, which ThreadSanitizer can follow)
find_package(OpenMP REQUIRED COMPONENTS C)
# fftw_make_planner_thread_safe (td_spectrum plans on any thread)
find_library(FFTW_THREADS fftw3_threads REQUIRED)
target_link_libraries(tdcore PUBLIC OpenMP::OpenMP_C ${FFTW_THREADS})
target_link_libraries(tdcore PUBLIC PkgConfig::INIH PkgConfig::FFTW PkgConfig::LAPACKE PkgConfig::BLAS Threads::Threads ${CMAKE_DL_LIBS}
                      ${SUNDIALS_ARKODE} ${SUNDIALS_NVECSERIAL} ${MATH_LIBRARY})
# The EHL solver's inner loops (the banded triangular solves, the Jacobian
# products, the Gram-Schmidt of GMRES) are short loops over contiguous
# arrays that gcc vectorizes at -O3 only: the film table is ~25 % faster.
set_source_files_properties(td_ehl.c td_ehl_grid.c td_ehl_start.c td_ehl_sensitivity.c td_ehl_newton.c td_ehl_krylov.c td_rheology.c
                            PROPERTIES
                            COMPILE_OPTIONS "$<$<CONFIG:Release>:-O3>")
