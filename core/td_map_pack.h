/* A sweep result (a map's row) as one flat buffer of bytes, and back:
 * for tribodyn-mpi, whose ranks compute rows and send them to rank 0.
 * Everything td_sweep_result holds goes in (the swept parameter, the
 * options, the values and dimensionless groups, each branch's arrays:
 * period, regime, steps, settling, the doubles, the Poincare points,
 * valid and validity, for up, down, compare_up and compare_down, and the
 * deltas), in the machine's own representation: the buffer is read by
 * the same program on the same architecture (the ranks of one job), and
 * unpacking gives back every number bit for bit. */
#ifndef TD_MAP_PACK_H
#define TD_MAP_PACK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "td_sweep.h"

/* A swept parameter as TD_SWEEP_PARAM_BYTES bytes: the key as its index
 * in the key table (a pointer means nothing in another process or run),
 * the name, the kind, per_unit and the label. The unpack gives false,
 * and *sp unusable, for an index or kind that is not one. (td_sweep_pack
 * and the study cache's map both use it.) */
#define TD_SWEEP_PARAM_BYTES \
    (sizeof(int64_t) + sizeof(((td_sweep_param *)0)->name) + sizeof(int32_t) + sizeof(double) + \
     sizeof(((td_sweep_param *)0)->label))
void td_sweep_param_pack(const td_sweep_param *sp, unsigned char out[TD_SWEEP_PARAM_BYTES]);
bool td_sweep_param_unpack(const unsigned char in[TD_SWEEP_PARAM_BYTES], td_sweep_param *sp);

/* Bytes td_sweep_pack writes for r. */
size_t td_sweep_pack_size(const td_sweep_result *r);

/* r into buf (size bytes, at least td_sweep_pack_size(r)); TD_ERR_INVALID
 * if it does not fit. */
td_status td_sweep_pack(const td_sweep_result *r, void *buf, size_t size, td_error *err);

/* A result from a buffer td_sweep_pack wrote (r allocated here;
 * td_sweep_free). A buffer that is short, too long, of another format or
 * inconsistent is TD_ERR_INVALID, and r then holds nothing. */
td_status td_sweep_unpack(const void *buf, size_t size, td_sweep_result *r, td_error *err);

#endif
