add_executable(tribodyn
  main.c
  cli.c
  json.c
  cmd_run.c
  cmd_bench.c
  cmd_ehl.c
  cmd_film.c
  cmd_figures.c
  tui_main.c
  tui_script.c
  tui_draw.c
  tui_views.c
  tui_decimated.c
  tui_keys.c
  tui_params.c
  tui_worker.c
  tui_raster.c
  tui_map.c
  tui_stale.c
  tui_files.c
  tui_png.c
  tui_help.c
  tui_classroom.c
  tui_snapshot.c
  tui_mouse.c
  cmd_sweep.c
  cmd_map.c
  map_job.c
  cmd_complete.c
)
# presets by name: share/tribodyn/presets found from the binary's own
# directory, so that an installed or unpacked tree works wherever it is
include(GNUInstallDirs)
file(RELATIVE_PATH TD_BIN_TO_DATADIR ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR})
target_compile_definitions(tribodyn PRIVATE TD_BIN_TO_DATADIR="${TD_BIN_TO_DATADIR}")
pkg_check_modules(NCURSESW REQUIRED IMPORTED_TARGET ncursesw)
pkg_check_modules(CHAFA REQUIRED IMPORTED_TARGET chafa)
target_link_libraries(tribodyn PRIVATE tdcore tdrender tdbench PkgConfig::NCURSESW PkgConfig::CHAFA)
# wide-character curses (cchar_t, mvin_wch)
target_compile_definitions(tribodyn PRIVATE _XOPEN_SOURCE_EXTENDED)
# the binary sits at the top of the build tree: build/<preset>/tribodyn
set_target_properties(tribodyn PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# tribodyn-mpi: map and sweep over MPI ranks (Open MPI: libopenmpi-dev), built
# only when MPI is found; the interactive tribodyn never links MPI (MPI_Init
# alone costs about half a second)
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
  add_executable(tribodyn-mpi mpi_main.c cli.c json.c map_job.c cmd_sweep.c)
  target_link_libraries(tribodyn-mpi PRIVATE tdcore MPI::MPI_C)
  target_compile_definitions(tribodyn-mpi PRIVATE TD_BIN_TO_DATADIR="${TD_BIN_TO_DATADIR}")
  set_target_properties(tribodyn-mpi PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  install(TARGETS tribodyn-mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
else()
  message(STATUS "MPI not found: tribodyn-mpi is not built (scripts/setup-deps installs libopenmpi-dev)")
endif()

# bin/tribodyn links the physics statically (tdcore): it needs no RPATH and
# no LD_LIBRARY_PATH in the installed tree
install(TARGETS tribodyn RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
