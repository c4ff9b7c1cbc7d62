/* GENERATED FILE - do not edit: sil-tune --emit writes it (sil/tools/sil_tune.py, docs/tune.md).
 *
 * The controller gains a tuning study chose, applied by ctl_params_default() over the
 * hand-set defaults (ctl_params_set names). This is the file before any study: written by
 * hand in sil-tune's format, no gains, the hand-set defaults fly (docs/balance.md section 4);
 * the committed study (sil/tune/gains.study) runs once the default plant is settled.
 */
#ifndef FIRMWARE_CTL_GAINS_H
#define FIRMWARE_CTL_GAINS_H

#define CTL_GAINS_STUDY_SHA256 ""
#define CTL_GAINS_COUNT 0

/* { parameter name (ctl_params_set), value }, ended by a NULL name */
#define CTL_GAINS { \
    { (const char *)0, 0.0f } \
}

#endif /* FIRMWARE_CTL_GAINS_H */
