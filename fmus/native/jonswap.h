/* The components of a JONSWAP sea as motion/wave_moment.py synthesises them,
 * numpy's random generator (PCG64 seeded through SeedSequence) included, so
 * that the same seed gives the same sea as the Python FMU. */

#ifndef SLOSH_JONSWAP_H
#define SLOSH_JONSWAP_H

#include <stdint.h>

/* a, w, phi of n components (arrays of n) for the significant amplitude Hs = 2 sqrt(m0) [N m], the peak
 * frequency wp [rad/s], the peak enhancement gamma and the seed. */
void jonswap_components(double hs, double wp, double gamma, uint32_t seed, int n, double *a, double *w, double *phi);

/* The first k doubles numpy's default_rng(seed).random(k) gives (tested against numpy). */
void numpy_uniform(uint32_t seed, int k, double *out);

#endif
