# Drawing, never physics: Cairo figures, offscreen GL surfaces, terminal rasters.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_library(tdrender STATIC
  td_plot.c
  td_plot_annotate.c
  td_plot_axes.c
  td_plot_layout.c
  td_plot_legend.c
  td_plot_file.c
  td_plot_ticks.c
  td_clip.c
  td_plot_text.c
  td_colormap.c
  td_glctx_osmesa.c
  td_surface.c
  td_surface_scene.c
  td_surface_raster.c
  td_figures.c
  td_figures_response.c
  td_figures_contact.c
  td_film_surface.c
  td_figures_beyond.c
  td_figures_map.c
  td_braille.c
  td_decimate.c
)
target_include_directories(tdrender PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# OSMesa's headers only: the library is opened at the first 3-D view (td_gl.h)
target_include_directories(tdrender PRIVATE ${OSMESA_INCLUDE_DIRS})
target_link_libraries(tdrender PUBLIC tdcore PkgConfig::CAIRO ${MATH_LIBRARY} ${CMAKE_DL_LIBS} Threads::Threads)
