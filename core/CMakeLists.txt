# The physics library: no terminal I/O, no globals, re-entrant.
# Its sources are compiled once (position-independent) into an object library
# that makes both the static tdcore, which the programs and tests link (they
# use internal functions too), and the shared libtribodyn, which is installed
# and exports only the public API (libtribodyn.map).
add_library(tdcore_objects OBJECT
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
set_target_properties(tdcore_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(tdcore_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# sweeps and basins run their independent integrations on all cores (gcc's
# libgomp; LLVM's libomp in the tsan preset, which ThreadSanitizer can follow)
find_package(OpenMP REQUIRED COMPONENTS C)
# fftw_make_planner_thread_safe (td_spectrum plans on any thread)
find_library(FFTW_THREADS fftw3_threads REQUIRED)
# (on the object library, the compile flags -fopenmp and the deps' include
# directories; both libraries below link the same list)
set(TD_CORE_DEPS OpenMP::OpenMP_C ${FFTW_THREADS} PkgConfig::INIH PkgConfig::FFTW PkgConfig::LAPACKE PkgConfig::BLAS
    Threads::Threads ${CMAKE_DL_LIBS} ${SUNDIALS_ARKODE} ${SUNDIALS_NVECSERIAL} ${MATH_LIBRARY})
target_link_libraries(tdcore_objects PUBLIC ${TD_CORE_DEPS})
# The EHL solver's inner loops (the banded triangular solves, the Jacobian
# products, the Gram-Schmidt of GMRES) are short loops over contiguous
# arrays that gcc vectorizes at -O3 only: the film table is ~25 % faster.
set_source_files_properties(td_ehl.c td_ehl_grid.c td_ehl_start.c td_ehl_sensitivity.c td_ehl_newton.c td_ehl_krylov.c td_rheology.c
                            PROPERTIES
                            COMPILE_OPTIONS "$<$<CONFIG:Release>:-O3>")

# the static library of the build: every function, internal ones included
add_library(tdcore STATIC $<TARGET_OBJECTS:tdcore_objects>)
target_include_directories(tdcore PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tdcore PUBLIC ${TD_CORE_DEPS})

# The public API, installed to include/tribodyn/: what a program needs to
# build a model, solve an EHL contact, read the film table, run the pipeline
# and the sweeps, and report errors. The other headers of core/ are internal
# (td_atomic.h, td_ehl_internal.h, td_sweep_internal.h, td_map_pack.h,
# td_study.h, td_study_cache.h): no public header includes them
# (tests/test_exports.sh checks it). Full paths; the tests use the list too.
set(TD_PUBLIC_HEADERS)
foreach(h tribodyn.h td_status.h td_params.h td_preset.h td_gear.h td_pwgrid.h td_mesh.h td_rheology.h td_ehl.h
          td_film.h td_film_cache.h td_film_formulas.h td_cycle.h td_dynamics.h td_analysis.h td_pipeline.h
          td_sweep.h td_map.h td_spectrum.h td_lyapunov.h)
  list(APPEND TD_PUBLIC_HEADERS ${CMAKE_CURRENT_SOURCE_DIR}/${h})
endforeach()
set(TD_PUBLIC_HEADERS ${TD_PUBLIC_HEADERS} PARENT_SCOPE)

# The shared library libtribodyn.so.SOVERSION: the same objects, linked with
# a version script that exports exactly the functions of the public headers
# (tests/test_exports.sh compares them) and hides the rest. Its dependencies
# are private: none of its headers includes theirs, so a program that uses
# it needs nothing else to compile or link.
add_library(tribodyn_shared SHARED $<TARGET_OBJECTS:tdcore_objects>)
add_library(tribodyn::tribodyn ALIAS tribodyn_shared)
set(TD_VERSION_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/libtribodyn.map)
set_target_properties(tribodyn_shared PROPERTIES
  OUTPUT_NAME tribodyn
  EXPORT_NAME tribodyn
  VERSION ${PROJECT_VERSION}
  SOVERSION ${TD_SOVERSION}
  LINK_DEPENDS ${TD_VERSION_SCRIPT})
target_link_options(tribodyn_shared PRIVATE "LINKER:--version-script=${TD_VERSION_SCRIPT}")
target_link_libraries(tribodyn_shared PRIVATE ${TD_CORE_DEPS})
# users include <tribodyn/td_ehl.h> (or <tribodyn/tribodyn.h>): installed,
# from include/; in this build (tribodyn::tribodyn), through a link named
# tribodyn to this directory
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/include)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/include/tribodyn SYMBOLIC)
target_include_directories(tribodyn_shared INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
                                                     $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

install(TARGETS tribodyn_shared EXPORT tribodynTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${TD_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tribodyn)
