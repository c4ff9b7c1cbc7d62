/* The round trip's hops, measured (docs/sil.md "Round trip"): CLOCK_MONOTONIC timestamps taken
 * in our code at each end of each hop, one record per tick in each node, combined by the
 * simulator after the run into run.json "transport_hops_us". CLOCK_MONOTONIC is one clock for
 * every process of a host, so a hop from one node to the other is a plain difference.
 *
 * LCM's udpm provider also stamps each datagram with the kernel's receive time (SO_TIMESTAMP,
 * CLOCK_REALTIME, 1 us: lcm_recv_buf_t.recv_utime); mapped to CLOCK_MONOTONIC it splits each
 * hop into "until the kernel queued the datagram on the receiver's socket" and "from there to
 * our handler" (LCM's receive thread, its queue and notify pipe, the main thread's wake-up).
 *
 * The controller node writes its records to a file (--hops FILE) when the run ends, before it
 * answers the shutdown; the simulator reads it (sil-run passes the same FILE to both). None of
 * this is in the LCM log or the CSV files: wall-clock figures only. */
#ifndef SIL_SIL_HOPS_H
#define SIL_SIL_HOPS_H

#include <stdint.h>
#include <stdio.h>

/* The controller node, per sensor frame it answered (ns, CLOCK_MONOTONIC; 0: not taken). */
typedef struct {
    int64_t seq;
    int64_t kernel_ns;    /* the sensor datagram's kernel receive stamp */
    int64_t recv_ns;      /* our sensor handler entered (before decoding) */
    int64_t step_ns;      /* time inside ctl_step (a duration) */
    int64_t cmd_pub_ns;   /* command encoded: lcm_publish called */
    int64_t cmd_sent_ns;  /* command lcm_publish returned */
    int64_t tm_sent_ns;   /* telemetry lcm_publish returned */
} sil_ctl_hop_t;

/* The simulator node, per tick. */
typedef struct {
    int64_t pub_ns;        /* sensor frame encoded: lcm_publish called */
    int64_t sent_ns;       /* sensor lcm_publish returned */
    int64_t cmd_kernel_ns; /* the command datagram's kernel receive stamp */
    int64_t cmd_ns;        /* our command handler entered */
    int64_t tm_kernel_ns;
    int64_t tm_ns;         /* our telemetry handler entered */
    int64_t done_ns;       /* the wait for the command returned (the simulator steps on it) */
    int64_t tm_wait_ns;    /* time waiting for the telemetry after the step (a duration) */
} sil_sim_hop_t;

/* CLOCK_REALTIME minus CLOCK_MONOTONIC, ns, sampled now (to map recv_utime). */
int64_t sil_realtime_offset_ns(void);
/* lcm_recv_buf_t.recv_utime (us, CLOCK_REALTIME) to CLOCK_MONOTONIC ns; 0 stays 0. */
int64_t sil_kernel_stamp_ns(int64_t recv_utime, int64_t offset_ns);

/* Append rec to *arr (grown by doubling: no allocation per message after warm-up).
   Returns 0, or -1 when out of memory (the record is dropped). */
int sil_ctl_hops_push(sil_ctl_hop_t **arr, int64_t *n, int64_t *cap, const sil_ctl_hop_t *rec);

/* Write n records to path (via path.tmp and rename). Returns 0 on success. */
int sil_ctl_hops_write(const char *path, const sil_ctl_hop_t *recs, int64_t n);
/* Read a file sil_ctl_hops_write wrote; *recs is malloc'ed (free it). Returns the count,
   or -1 (missing or malformed file; *recs NULL). */
int64_t sil_ctl_hops_read(const char *path, sil_ctl_hop_t **recs);

/* The hop table as a JSON object: per hop {"n", "mean", "min", "p50", "p99", "max"} in us,
   over the ticks 0..nsim-1; ctl may be NULL (a controller that does not report: only the
   simulator's hops). kernel: the stamps are the kernel's (udpm), else they are not used. */
void sil_hops_json(FILE *f, const sil_sim_hop_t *sim, int64_t nsim, const sil_ctl_hop_t *ctl,
                   int64_t nctl, int kernel);

#endif /* SIL_SIL_HOPS_H */
