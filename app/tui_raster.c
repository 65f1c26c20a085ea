/* Raster views (the 3-D surface) in the terminal, through chafa: the image
 * becomes cells of block symbols (ASCII where the locale is not UTF-8) in
 * the colours the terminal has, drawn with ncurses like everything else;
 * or, when asked for, an inline sixel or kitty image written past ncurses
 * into cells ncurses keeps blank. */
#include <cairo.h>
#include <chafa.h>
#include <ncurses.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <unistd.h>
#include <wchar.h>

#include "tui.h"

/* chafa 1.12 hands back packed RGB even in its indexed modes: the nearest
 * colour of the terminal's palette (the xterm 6x6x6 cube and grey ramp for
 * 256 colours, the eight basic ones otherwise). */
static int palette_index(int rgb, int colors)
{
    int r = (rgb >> 16) & 255, g = (rgb >> 8) & 255, b = rgb & 255;
    if (colors >= 256) {
        static const int level[6] = {0, 95, 135, 175, 215, 255};
        int ci[3], best_cube = 0, err_cube = 0;
        const int c[3] = {r, g, b};
        for (int k = 0; k < 3; k++) {
            int bi = 0;
            for (int i = 1; i < 6; i++)
                if (abs(level[i] - c[k]) < abs(level[bi] - c[k]))
                    bi = i;
            ci[k] = bi;
            err_cube += (level[bi] - c[k]) * (level[bi] - c[k]);
        }
        best_cube = 16 + 36 * ci[0] + 6 * ci[1] + ci[2];
        int grey = (r + g + b) / 3, gi = grey < 8 ? 0 : grey > 238 ? 23 : (grey - 8) / 10;
        int gv = 8 + 10 * gi, err_grey = (gv - r) * (gv - r) + (gv - g) * (gv - g) + (gv - b) * (gv - b);
        return err_grey < err_cube ? 232 + gi : best_cube;
    }
    /* the basic eight: black red green yellow blue magenta cyan white */
    int best = 0, best_err = 1 << 30;
    for (int i = 0; i < 8; i++) {
        int pr = i & 1 ? 205 : 0, pg = i & 2 ? 205 : 0, pb = i & 4 ? 205 : 0;
        if (i == 7)
            pr = pg = pb = 229;
        int e = (pr - r) * (pr - r) + (pg - g) * (pg - g) + (pb - b) * (pb - b);
        if (e < best_err) {
            best_err = e;
            best = i;
        }
    }
    return best;
}

/* Colour pairs for (fg, bg), made on first use from pair 16 up (the plots
 * use the first few); 0 when the terminal has no more. */
static short pair_for(tui *t, int fg, int bg)
{
    if (fg < 0 || bg < 0 || fg > 255 || bg > 255)
        return 0;
    int key = fg * 256 + bg;
    if (t->raster_pair[key])
        return t->raster_pair[key];
    if (t->raster_next < 16)
        t->raster_next = 16;
    if (t->raster_next >= COLOR_PAIRS || t->raster_next >= 32767)
        return 0;
    short p = (short)t->raster_next++;
    init_pair(p, (short)fg, (short)bg);
    t->raster_pair[key] = p;
    return p;
}

void tui_raster_draw(tui *t, cairo_surface_t *img, int y0, int x0, int rows, int cols)
{
    int w = cairo_image_surface_get_width(img), h = cairo_image_surface_get_height(img);
    int cw = cols, ch = rows;
    /* terminal cells are about twice as high as wide */
    chafa_calc_canvas_geometry(w, h, &cw, &ch, 0.5f, TRUE, FALSE);
    if (cw < 1 || ch < 1)
        return;
    ChafaCanvasMode mode = CHAFA_CANVAS_MODE_FGBG;
    if (t->colors && COLORS >= 256)
        mode = CHAFA_CANVAS_MODE_INDEXED_240;
    else if (t->colors && COLORS >= 8)
        mode = CHAFA_CANVAS_MODE_INDEXED_8;
    ChafaSymbolMap *map = chafa_symbol_map_new();
    /* blocks only: line-drawing symbols turn shading into scribbles */
    chafa_symbol_map_add_by_tags(map, t->utf8 ? (ChafaSymbolTags)(CHAFA_SYMBOL_TAG_BLOCK | CHAFA_SYMBOL_TAG_SPACE)
                                              : CHAFA_SYMBOL_TAG_ASCII);
    ChafaCanvasConfig *cfg = chafa_canvas_config_new();
    chafa_canvas_config_set_geometry(cfg, cw, ch);
    chafa_canvas_config_set_canvas_mode(cfg, mode);
    chafa_canvas_config_set_symbol_map(cfg, map);
    ChafaCanvas *cv = chafa_canvas_new(cfg);
    cairo_surface_flush(img);
    /* Cairo's ARGB32 on a little-endian machine is premultiplied BGRA8 */
    chafa_canvas_draw_all_pixels(cv, CHAFA_PIXEL_BGRA8_PREMULTIPLIED, cairo_image_surface_get_data(img), w, h,
                                 cairo_image_surface_get_stride(img));
    int ox = x0 + (cols - cw) / 2, oy = y0 + (rows - ch) / 2;
    for (int y = 0; y < ch; y++)
        for (int x = 0; x < cw; x++) {
            wchar_t wc[2] = {(wchar_t)chafa_canvas_get_char_at(cv, x, y), 0};
            short pair = 0;
            if (mode != CHAFA_CANVAS_MODE_FGBG) {
                int fg, bg;
                chafa_canvas_get_colors_at(cv, x, y, &fg, &bg);
                pair = pair_for(t, fg < 0 ? -1 : palette_index(fg, COLORS), bg < 0 ? -1 : palette_index(bg, COLORS));
            }
            cchar_t cc;
            setcchar(&cc, wc, A_NORMAL, pair, NULL);
            mvadd_wch(oy + y, ox + x, &cc);
        }
    chafa_canvas_unref(cv);
    chafa_canvas_config_unref(cfg);
    chafa_symbol_map_unref(map);
}

/* ---- inline images ---- */

static const char *const image_names[IMAGES_COUNT] = {"off", "sixel", "kitty"};

const char *tui_images_name(tui_images m)
{
    return m >= 0 && m < IMAGES_COUNT ? image_names[m] : "?";
}

int tui_images_parse(const char *name)
{
    for (int m = 0; m < IMAGES_COUNT; m++)
        if (strcmp(name, image_names[m]) == 0)
            return m;
    return -1;
}

/* The pixel size of a cell: the terminal's when it reports one, else a
 * common 10 x 20 (tmux and many SSH paths report zero pixels). */
static void cell_pixels(int *w, int *h)
{
    struct winsize ws;
    *w = 10;
    *h = 20;
    if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0 && ws.ws_row > 0 && ws.ws_xpixel > 0 &&
        ws.ws_ypixel > 0) {
        *w = ws.ws_xpixel / ws.ws_col > 0 ? ws.ws_xpixel / ws.ws_col : 10;
        *h = ws.ws_ypixel / ws.ws_row > 0 ? ws.ws_ypixel / ws.ws_row : 20;
    }
}

static bool same_placement(const tui_placement *a, const tui_placement *b)
{
    return a->img == b->img && a->mode == b->mode && a->y == b->y && a->x == b->x && a->rows == b->rows && a->cols == b->cols;
}

/* The escape sequences of the image, to be written at the cell (y, x). */
static GString *image_sequence(tui_images mode, cairo_surface_t *img, int rows, int cols, int *out_rows,
                               int *out_cols)
{
    int w = cairo_image_surface_get_width(img), h = cairo_image_surface_get_height(img);
    int cpw, cph;
    cell_pixels(&cpw, &cph);
    int cw = cols, ch = rows;
    chafa_calc_canvas_geometry(w, h, &cw, &ch, (float)cpw / (float)cph, TRUE, FALSE);
    if (cw < 1 || ch < 1)
        return NULL;
    ChafaCanvasConfig *cfg = chafa_canvas_config_new();
    chafa_canvas_config_set_geometry(cfg, cw, ch);
    chafa_canvas_config_set_cell_geometry(cfg, cpw, cph);
    chafa_canvas_config_set_canvas_mode(cfg, CHAFA_CANVAS_MODE_TRUECOLOR);
    chafa_canvas_config_set_pixel_mode(cfg, mode == IMAGES_KITTY ? CHAFA_PIXEL_MODE_KITTY : CHAFA_PIXEL_MODE_SIXELS);
    ChafaCanvas *cv = chafa_canvas_new(cfg);
    cairo_surface_flush(img);
    chafa_canvas_draw_all_pixels(cv, CHAFA_PIXEL_BGRA8_PREMULTIPLIED, cairo_image_surface_get_data(img), w, h,
                                 cairo_image_surface_get_stride(img));
    /* the fallback sequences are the standard ones; the user chose the mode */
    ChafaTermInfo *ti = chafa_term_db_get_fallback_info(chafa_term_db_get_default());
    GString *gs = chafa_canvas_print(cv, ti);
    chafa_term_info_unref(ti);
    chafa_canvas_unref(cv);
    chafa_canvas_config_unref(cfg);
    *out_rows = ch;
    *out_cols = cw;
    return gs;
}

/* ncurses believes the cursor is where it left it; after bytes it did not
 * write, put it back there so that its next relative move is right. */
static void resync_cursor(void)
{
    int y, x;
    getyx(curscr, y, x);
    printf("\033[%d;%dH", y + 1, x + 1);
}

void tui_images_flush(tui *t)
{
    tui_placement *want = &t->image_want, *shown = &t->image_shown;
    if (same_placement(want, shown))
        return;
    if (shown->img) {
        if (shown->mode == IMAGES_KITTY) {
            fputs("\033_Ga=d,q=2\033\\", stdout); /* delete every placement */
        } else {
            /* sixel pixels stay until text is written over them, and ncurses
             * thinks those cells blank already: repaint the whole screen */
            clearok(curscr, TRUE);
            refresh();
        }
        memset(shown, 0, sizeof *shown);
    }
    if (want->img && want->mode != IMAGES_OFF) {
        int ir = 0, ic = 0;
        GString *gs = image_sequence(want->mode, want->img, want->rows, want->cols, &ir, &ic);
        if (gs) {
            int oy = want->y + (want->rows - ir) / 2, ox = want->x + (want->cols - ic) / 2;
            printf("\033[%d;%dH", oy + 1, ox + 1);
            fwrite(gs->str, 1, gs->len, stdout);
            g_string_free(gs, TRUE);
            resync_cursor();
            *shown = *want;
        }
    }
    fflush(stdout);
}

void tui_images_forget(tui *t)
{
    if (t->image_shown.img && t->image_shown.mode == IMAGES_KITTY) {
        fputs("\033_Ga=d,q=2\033\\", stdout);
        fflush(stdout);
    }
    memset(&t->image_shown, 0, sizeof t->image_shown);
}
