/* tribodyn: the physics of spur gear tribo-dynamics as a C library
 * (libtribodyn, pkg-config tribodyn, CMake tribodyn::tribodyn).
 *
 * The parameter set and presets, the involute geometry and mesh stiffness,
 * the transient non-Newtonian EHL line-contact solver, the oil film
 * stiffness and damping table along the mesh cycle (with its cache), the
 * gear dynamics and their analysis, the pipeline from a parameter set to a
 * steady response, sweeps, maps, spectra and Lyapunov exponents, and the
 * status codes and error reports every function uses. No terminal I/O and
 * no global state of the model: every result lives in the structs the caller
 * passes (the one shared thing is FFTW's planner, made safe to use from any
 * thread).
 *
 * This header includes every public header; each can also be included on
 * its own (<tribodyn/td_ehl.h>). docs/api.md (share/doc/tribodyn/api.md when
 * installed) says what each function does, who owns what, thread safety and
 * error handling, with examples; examples/ (share/doc/tribodyn/examples/)
 * has two complete programs. */
#ifndef TRIBODYN_H
#define TRIBODYN_H

#include "td_status.h"
#include "td_params.h"
#include "td_preset.h"
#include "td_gear.h"
#include "td_pwgrid.h"
#include "td_mesh.h"
#include "td_rheology.h"
#include "td_ehl.h"
#include "td_film_formulas.h"
#include "td_film.h"
#include "td_film_cache.h"
#include "td_cycle.h"
#include "td_dynamics.h"
#include "td_analysis.h"
#include "td_pipeline.h"
#include "td_sweep.h"
#include "td_map.h"
#include "td_spectrum.h"
#include "td_lyapunov.h"

#endif
