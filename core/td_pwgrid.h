/* Piecewise-smooth tabulated functions.
 *
 * The tooth-pair quantities along the path of contact jump where the number
 * of pairs in contact changes (points D and B), and the mesh-cycle
 * coefficients jump at the same instants. A td_pwgrid splits the domain into
 * zones at those breaks; each zone has its own uniform nodes, including both
 * of its end points, so a function is stored with its left and right limits
 * at every break and is never interpolated across one. Within a zone,
 * interpolation is cubic Hermite with fourth-order finite-difference slopes
 * (error O(h^4) for smooth data). */
#ifndef TD_PWGRID_H
#define TD_PWGRID_H

#include "td_status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define TD_PW_MAX_ZONES 16

typedef struct {
    int zones;
    double edge[TD_PW_MAX_ZONES + 1];  /* zone z spans [edge[z], edge[z+1]] */
    int first[TD_PW_MAX_ZONES + 1];    /* nodes of zone z: first[z] .. first[z+1]-1 */
    double inv_h[TD_PW_MAX_ZONES];     /* 1 / node spacing of zone z */
    int nodes;
    double *x;                         /* node coordinates, zone by zone */
} td_pwgrid;

/* Splits [edges[0], edges[zones]] into the given zones and distributes about
 * `nodes` nodes in proportion to zone length, at least 5 per zone. */
td_status td_pwgrid_init(td_pwgrid *g, int zones, const double *edges, int nodes, td_error *err);
void td_pwgrid_free(td_pwgrid *g);

/* The zone containing x: a break belongs to the zone on its right, the last
 * edge to the last zone; x outside the domain is clamped. */
int td_pwgrid_zone(const td_pwgrid *g, double x);

/* Zone of node i. */
int td_pwgrid_node_zone(const td_pwgrid *g, int i);

/* Slopes dv/dx at the nodes of v, zone by zone (never across a break). */
void td_pwgrid_slopes(const td_pwgrid *g, const double *v, double *dv);

/* Value at x of the function (v, dv) on zone `zone` (x is clamped to it). */
double td_pwgrid_eval(const td_pwgrid *g, const double *v, const double *dv, int zone, double x);

/* Two functions on the same grid at once (one locate, shared weights). */
void td_pwgrid_eval2(const td_pwgrid *g, const double *v1, const double *dv1, const double *v2,
                     const double *dv2, int zone, double x, double *out1, double *out2);

#ifdef __cplusplus
}
#endif

#endif
