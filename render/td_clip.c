/* Line clipping, shared by the Cairo plots and the braille canvas. */
#include "td_plot.h"

#include <math.h>

/* Liang-Barsky. A clipped end is put exactly on the edge that cut it and
 * its other coordinate clamped into the box: with ends at 1e300, x0 + t dx
 * has lost everything below 1e284, and a vertical line would otherwise
 * shrink to a dot. */
bool td_clip_segment(const double box[4], double *x0, double *y0, double *x1, double *y1, bool *cut0, bool *cut1)
{
    const double xmin = box[0], xmax = box[1], ymin = box[2], ymax = box[3];
    double dx = *x1 - *x0, dy = *y1 - *y0, t0 = 0, t1 = 1;
    double p[4] = {-dx, dx, -dy, dy};
    double q[4] = {*x0 - xmin, xmax - *x0, *y0 - ymin, ymax - *y0};
    int e0 = -1, e1 = -1;
    for (int i = 0; i < 4; i++) {
        if (p[i] == 0) {
            if (q[i] < 0)
                return false;
        } else {
            double r = q[i] / p[i];
            if (p[i] < 0) {
                if (r > t1)
                    return false;
                if (r > t0)
                    t0 = r, e0 = i;
            } else {
                if (r < t0)
                    return false;
                if (r < t1)
                    t1 = r, e1 = i;
            }
        }
    }
    double ax = *x0 + t0 * dx, ay = *y0 + t0 * dy, bx = *x0 + t1 * dx, by = *y0 + t1 * dy;
    if (e0 >= 0)
        *(e0 < 2 ? &ax : &ay) = box[e0];
    if (e1 >= 0)
        *(e1 < 2 ? &bx : &by) = box[e1];
    /* a NaN from an overflowed difference must not reach a pixel */
    if (!isfinite(ax) || !isfinite(ay) || !isfinite(bx) || !isfinite(by))
        return false;
    *x0 = fmin(fmax(ax, xmin), xmax);
    *y0 = fmin(fmax(ay, ymin), ymax);
    *x1 = fmin(fmax(bx, xmin), xmax);
    *y1 = fmin(fmax(by, ymin), ymax);
    if (cut0)
        *cut0 = t0 > 0;
    if (cut1)
        *cut1 = t1 < 1;
    return true;
}
