/* Colours: the Okabe-Ito cycle for series, Green's cubehelix for maps and
 * surfaces, viridis for the parameter map's amplitude. */
#include "td_plot.h"

#include <math.h>

/* Okabe and Ito (2008), "Color Universal Design", in 0-255. Ordered so the
 * first three (blue, orange, bluish green) stay apart for every kind of
 * colour blindness; yellow, weak on white paper, comes last. */
static const unsigned char okabe_ito[][3] = {
    {0, 114, 178},   /* blue */
    {230, 159, 0},   /* orange */
    {0, 158, 115},   /* bluish green */
    {213, 94, 0},    /* vermillion */
    {204, 121, 167}, /* reddish purple */
    {86, 180, 233},  /* sky blue */
    {0, 0, 0},       /* black */
    {240, 228, 66},  /* yellow */
};

#define NCOLORS ((int)(sizeof okabe_ito / sizeof okabe_ito[0]))

int td_plot_color_count(void)
{
    return NCOLORS;
}

void td_plot_color(int index, double rgb[3])
{
    int i = index % NCOLORS;
    if (i < 0)
        i += NCOLORS;
    for (int c = 0; c < 3; c++)
        rgb[c] = okabe_ito[i][c] / 255.0;
}

/* Cubehelix (D. A. Green 2011, Bull. Astr. Soc. India 39, 289): a helix
 * about the grey diagonal of the RGB cube whose perceived brightness
 * (0.30 R + 0.59 G + 0.11 B) is exactly lambda^gamma; the deviation from
 * grey is perpendicular to that brightness direction. The classic map:
 * start 0.5 (purple), -1.5 rotations, hue 1; with hue <= 1 every channel
 * stays inside [0, 1] (the largest excursion, blue's, is 0.99 lambda (1 -
 * lambda)), so no clipping can break the monotonic luminance. The ends stop
 * short of black and white so that the lowest and highest values still read
 * against the frame and the page. */
#define CH_START 0.5
#define CH_ROTATIONS (-1.5)
#define CH_HUE 1.0
#define CH_GAMMA 1.0
#define CH_LAMBDA_LO 0.04
#define CH_LAMBDA_HI 0.96

void td_colormap(double t, double rgb[3])
{
    if (isnan(t)) {
        rgb[0] = rgb[1] = rgb[2] = 0.5;
        return;
    }
    if (t < 0)
        t = 0;
    if (t > 1)
        t = 1;
    double lambda = CH_LAMBDA_LO + (CH_LAMBDA_HI - CH_LAMBDA_LO) * t;
    double lg = pow(lambda, CH_GAMMA);
    double a = CH_HUE * lg * (1 - lg) / 2;
    double phi = 2 * M_PI * (CH_START / 3 + CH_ROTATIONS * lambda);
    double c = cos(phi), s = sin(phi);
    double v[3] = {lg + a * (-0.14861 * c + 1.78277 * s), lg + a * (-0.29227 * c - 0.90649 * s),
                   lg + a * (1.97294 * c)};
    for (int i = 0; i < 3; i++)
        rgb[i] = v[i] < 0 ? 0 : v[i] > 1 ? 1 : v[i];
}

/* The ten steps of viridis as published with it (matplotlib's viridis at
 * 0, 1/9, ..., 1; the same as R's viridis(10)). */
static const unsigned char viridis_steps[10][3] = {
    {0x44, 0x01, 0x54}, {0x48, 0x28, 0x78}, {0x3e, 0x4a, 0x89}, {0x31, 0x68, 0x8e}, {0x26, 0x82, 0x8e},
    {0x1f, 0x9e, 0x89}, {0x35, 0xb7, 0x79}, {0x6d, 0xcd, 0x59}, {0xb4, 0xde, 0x2c}, {0xfd, 0xe7, 0x25},
};

void td_colormap_viridis(double t, double rgb[3])
{
    if (isnan(t)) {
        rgb[0] = rgb[1] = rgb[2] = 0.5;
        return;
    }
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    double u = t * 9.0;
    int i = (int)u;
    if (i > 8)
        i = 8;
    double f = u - i;
    for (int c = 0; c < 3; c++)
        rgb[c] = ((1.0 - f) * viridis_steps[i][c] + f * viridis_steps[i + 1][c]) / 255.0;
}
