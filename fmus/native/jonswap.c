/* jonswap.h: the random-phase synthesis of a JONSWAP sea (motion/wave_moment.py:
 * S(w) = C w^-5 exp(-5/4 (w_p/w)^4) gamma^r, DNV-RP-C205 eq. 3.5.5; one
 * component a bin over [0.6, 5] w_p, its frequency uniform in its bin and its
 * phase uniform in [0, 2 pi), a = sqrt(2 S dw), scaled to m0 = (Hs/2)^2), with
 * numpy's default_rng: SeedSequence (numpy/random/bit_generator.pyx) and
 * PCG64 XSL-RR (O'Neill 2014; numpy/random/src/pcg64), 128-bit arithmetic in
 * two 64-bit halves (C99). */

#include <math.h>

#include "jonswap.h"

#define BAND_LO 0.6 /* [w_p] motion/wave_moment.py BAND */
#define BAND_HI 5.0

/* --- SeedSequence(seed).generate_state(4, uint64) --------------------------- */
static uint32_t hashmix(uint32_t value, uint32_t *hash_const) {
    value ^= *hash_const;
    *hash_const *= 0x931e8875u; /* MULT_A */
    value *= *hash_const;
    value ^= value >> 16;
    return value;
}

static uint32_t mix(uint32_t x, uint32_t y) {
    uint32_t r = 0xca01f9ddu * x - 0x4973f715u * y; /* MIX_MULT_L, MIX_MULT_R */
    return r ^ (r >> 16);
}

static void seed_state(uint32_t seed, uint64_t out[4]) {
    uint32_t pool[4], hash_const = 0x43b0d7e5u; /* INIT_A; the entropy is the one word `seed` */
    for (int i = 0; i < 4; i++) pool[i] = hashmix(i == 0 ? seed : 0u, &hash_const);
    for (int src = 0; src < 4; src++)
        for (int dst = 0; dst < 4; dst++)
            if (src != dst) pool[dst] = mix(pool[dst], hashmix(pool[src], &hash_const));
    uint32_t words[8], h = 0x8b51f9ddu; /* INIT_B */
    for (int i = 0; i < 8; i++) {
        uint32_t v = pool[i % 4] ^ h;
        h *= 0x58f38dedu; /* MULT_B */
        v *= h;
        v ^= v >> 16;
        words[i] = v;
    }
    for (int i = 0; i < 4; i++) out[i] = (uint64_t)words[2 * i] | ((uint64_t)words[2 * i + 1] << 32);
}

/* --- PCG64 ------------------------------------------------------------------ */
typedef struct { uint64_t hi, lo; } u128;

static u128 add128(u128 a, u128 b) {
    u128 r = {a.hi + b.hi, a.lo + b.lo};
    r.hi += r.lo < a.lo;
    return r;
}

static u128 mul128(u128 a, u128 b) { /* the low 128 bits of a b */
    uint64_t a0 = a.lo & 0xffffffffu, a1 = a.lo >> 32, b0 = b.lo & 0xffffffffu, b1 = b.lo >> 32;
    uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
    uint64_t mid = (p00 >> 32) + (p01 & 0xffffffffu) + (p10 & 0xffffffffu);
    u128 r;
    r.lo = (mid << 32) | (p00 & 0xffffffffu);
    r.hi = p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32) + a.hi * b.lo + a.lo * b.hi;
    return r;
}

typedef struct { u128 state, inc; } Pcg64;

static void pcg_step(Pcg64 *g) {
    static const u128 MULT = {2549297995355413924ull, 4865540595714422341ull};
    g->state = add128(mul128(g->state, MULT), g->inc);
}

static uint64_t pcg_next(Pcg64 *g) { /* step, then XSL-RR of the new state */
    pcg_step(g);
    uint64_t x = g->state.hi ^ g->state.lo;
    unsigned rot = (unsigned)(g->state.hi >> 58);
    return (x >> rot) | (x << ((64u - rot) & 63u));
}

static void pcg_seed(Pcg64 *g, uint32_t seed) {
    uint64_t v[4];
    seed_state(seed, v);
    u128 initstate = {v[0], v[1]}, initseq = {v[2], v[3]};
    g->state.hi = g->state.lo = 0;
    g->inc.hi = (initseq.hi << 1) | (initseq.lo >> 63);
    g->inc.lo = (initseq.lo << 1) | 1u;
    pcg_step(g);
    g->state = add128(g->state, initstate);
    pcg_step(g);
}

static double next_double(Pcg64 *g) { return (double)(pcg_next(g) >> 11) * (1.0 / 9007199254740992.0); }

void numpy_uniform(uint32_t seed, int k, double *out) {
    Pcg64 g;
    pcg_seed(&g, seed);
    for (int i = 0; i < k; i++) out[i] = next_double(&g);
}

/* --- the sea ---------------------------------------------------------------- */
void jonswap_components(double hs, double wp, double gamma, uint32_t seed, int n, double *a, double *w, double *phi) {
    Pcg64 g;
    pcg_seed(&g, seed);
    double lo = BAND_LO * wp, hi = BAND_HI * wp, dw = (hi - lo) / n, sum = 0.0;
    for (int i = 0; i < n; i++) w[i] = lo + dw * ((double)i + next_double(&g));
    for (int i = 0; i < n; i++) phi[i] = 0.0 + 2.0 * 3.14159265358979323846 * next_double(&g);
    for (int i = 0; i < n; i++) {
        double x = w[i], sigma = x <= wp ? 0.07 : 0.09;
        double r = exp(-((x - wp) * (x - wp)) / (2.0 * sigma * sigma * wp * wp));
        double shape = pow(x, -5.0) * exp(-1.25 * pow(wp / x, 4.0)) * pow(gamma, r);
        a[i] = sqrt(2.0 * shape * dw);
        sum += a[i] * a[i];
    }
    double scale = (0.5 * hs) / sqrt(0.5 * sum); /* m0 = (Hs/2)^2 */
    for (int i = 0; i < n; i++) a[i] *= scale;
}
