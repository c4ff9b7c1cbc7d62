/* GENERATED FILE - do not edit. Made by sil-tune 1.0 (sil/analysis/sil-tune --emit, docs/tune.md).
 *
 * The controller gains a tuning study chose, applied by ctl_params_default() over the
 * hand-set defaults (ctl_params_set names).
 *
 * study: sil/tune/gains.study (gains), sha256 ce18365fc2ae6a64c5e21007c9d876d91f0d88402dc8e3845a773e393009276f
 *   (the study file and the files it names, the seed and the --set keys)
 * seed: 1; sampler: tpe; 32 trials in batches of 4; build 6a008b29a08fafce
 * defaults (trial 0): ds_swing_ratio 0.002407, swing_excess 0.01396, settle_excess 0.99
 * point (trial 4): ds_swing_ratio 0.01712, swing_excess 0.007792, settle_excess 0.3808
 * held out: pair_scan.sweep on reference, 78 points: 9 worse, 0 better than the defaults
 * held out: pair_scan.sweep on motor, 78 points: 4 worse, 0 better than the defaults
 * held out: push_recovery_map_coarse.sweep on scenario, 24 points: 1 worse, 0 better than the defaults
 * point: the hand-set defaults, kept (--point defaults); the study: trial 4 is not recommended: worse than the defaults on 14 held-out pushes or map directions
 */
#ifndef FIRMWARE_CTL_GAINS_H
#define FIRMWARE_CTL_GAINS_H

#define CTL_GAINS_STUDY_SHA256 "ce18365fc2ae6a64c5e21007c9d876d91f0d88402dc8e3845a773e393009276f"
#define CTL_GAINS_COUNT 0

/* { parameter name (ctl_params_set), value }, ended by a NULL name */
#define CTL_GAINS { \
    { (const char *)0, 0.0f } \
}

#endif /* FIRMWARE_CTL_GAINS_H */
