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
  tui_draw.c
  tui_views.c
  tui_keys.c
  tui_params.c
  tui_worker.c
  tui_raster.c
  tui_map.c
  cmd_sweep.c
  cmd_map.c
  map_job.c
)
pkg_check_modules(NCURSESW REQUIRED IMPORTED_TARGET ncursesw)
pkg_check_modules(CHAFA REQUIRED IMPORTED_TARGET chafa)
target_link_libraries(tribodyn PRIVATE tdcore tdrender tdbench PkgConfig::NCURSESW PkgConfig::CHAFA)
# wide-character curses (cchar_t, mvin_wch)
target_compile_definitions(tribodyn PRIVATE _XOPEN_SOURCE_EXTENDED)
# the binary sits at the top of the build tree: build/<preset>/tribodyn
set_target_properties(tribodyn PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
