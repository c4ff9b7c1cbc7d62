/* GENERATED FILE - do not edit. Made by sil-tune (sil/tools/sil_tune.py --emit, docs/tune.md).
 *
 * The controller gains a tuning study chose, applied by ctl_params_default() over the
 * hand-set defaults (ctl_params_set names). None: the hand-set defaults fly
 * (docs/balance.md section 4); no study has been run on the default plant yet.
 */
#ifndef FIRMWARE_CTL_GAINS_H
#define FIRMWARE_CTL_GAINS_H

#define CTL_GAINS_COUNT 0

/* { parameter name (ctl_params_set), value }, ended by a NULL name */
#define CTL_GAINS { \
    { (const char *)0, 0.0f } \
}

#endif /* FIRMWARE_CTL_GAINS_H */
