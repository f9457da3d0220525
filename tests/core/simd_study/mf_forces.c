/* The Magic Formula's combined-slip forces (magic_formula.combined_with_coeffs: Fx, Fy,
   Fy0, SVyk), ported line by line to C for tests/core/simd_study.py: how fast the same
   arithmetic runs one corner at a time (gcc, exact IEEE: the bits of the numba core) and
   four corners at once (gcc's vectorizer and glibc's libmvec atan, sin, cos, exp). A
   measurement, not shipped code: the simulator's tyre model is the Python/numba one.
   MF_IDX_H names the header of parameter indices the study writes (magic_formula.PARAM_NAMES). */
#include <math.h>
#include <stdint.h>
#include MF_IDX_H
#define EPS 1e-6
#define A_MU 10.0
#define MIN_CAMBER_DEN 0.5
static inline double nz(double x) { if (fabs(x) >= EPS) return x; return x >= 0.0 ? EPS : -EPS; }
static inline double cden(double x) { double y = 1.0 + x; return y > MIN_CAMBER_DEN ? y : MIN_CAMBER_DEN; }
static inline double cos_atan(double x) { return 1.0 / sqrt(1.0 + x * x); }
static inline double sin_n_atan(double n, double x) {
    if (n == 2.0) return 2.0 * x / (1.0 + x * x);
    return sin(n * atan(x));
}
static inline double sgn(double x) { return x >= 0.0 ? 1.0 : -1.0; }
static inline double mfx(double x, double B, double C, double D, double E) {
    double bx = B * x;
    return D * sin(C * atan(bx - E * (bx - atan(bx))));
}
static inline double weight(double x, double shift, double B, double C, double E) {
    double xs = x + shift;
    double g = cos(C * atan(B * xs - E * (B * xs - atan(B * xs))));
    double g0 = cos(C * atan(B * shift - E * (B * shift - atan(B * shift))));
    return g / nz(g0);
}
static inline double lam_prime(double lam) { return A_MU * lam / (1.0 + (A_MU - 1.0) * lam); }
static inline double dfz_(const double *p, double Fz) { double fz0 = p[FNOMIN] * p[LFZO]; return (Fz - fz0) / fz0; }
static inline double fmin1(double a) { return a < 1.0 ? a : 1.0; }
typedef struct { double fx, fy, fy0, svyk; } Forces;

/* inlined everywhere: a call inside the omp simd loop would not vectorize */
static inline __attribute__((always_inline)) Forces combined(const double *p, double Fz, double kappa, double ta,
                                                             double gs, double mu) {
    double g2 = gs * gs, dfz = dfz_(p, Fz);
    double Bxa = (p[RBX1] + p[RBX3] * g2) * cos_atan(p[RBX2] * kappa) * p[LXAL];
    double Exa = fmin1(p[REX1] + p[REX2] * dfz);
    double Gxa = weight(ta, p[RHX1], Bxa, p[RCX1], Exa);
    /* fx0 coeffs */
    double lmux = p[LMUX] * mu;
    double C = p[PCX1] * p[LCX];
    double mux = (p[PDX1] + p[PDX2] * dfz) * lmux;
    double D = mux * Fz;
    double E = (p[PEX1] + p[PEX2] * dfz + p[PEX3] * dfz * dfz) * p[LEX];
    double K = Fz * (p[PKX1] + p[PKX2] * dfz) * exp(p[PKX3] * dfz) * p[LKX];
    double B = K / nz(C * D);
    double SH = (p[PHX1] + p[PHX2] * dfz) * p[LHX];
    double SV = Fz * (p[PVX1] + p[PVX2] * dfz) * p[LVX] * lam_prime(lmux);
    double kx = kappa + SH;
    E = fmin1(E * (1.0 - p[PEX4] * sgn(kx)));
    double Fx = Gxa * (mfx(kx, B, C, D, E) + SV);
    /* fy0 coeffs */
    double fz0 = p[FNOMIN] * p[LFZO];
    double lmuy = p[LMUY] * mu, lmuy_p = lam_prime(lmuy);
    double Cy = p[PCY1] * p[LCY];
    double muy = (p[PDY1] + p[PDY2] * dfz) / cden(p[PDY3] * g2) * lmuy;
    double Dy = muy * Fz;
    double Kya = (p[PKY1] * fz0 * sin_n_atan(p[PKY4], Fz / ((p[PKY2] + p[PKY5] * g2) * fz0))
                  / cden(p[PKY3] * g2) * p[LKY]);
    double By = Kya / nz(Cy * Dy);
    double SVg = Fz * (p[PVY3] + p[PVY4] * dfz) * gs * p[LKYC] * lmuy_p;
    double SVy = Fz * (p[PVY1] + p[PVY2] * dfz) * p[LVY] * lmuy_p + SVg;
    double Kyg0 = Fz * (p[PKY6] + p[PKY7] * dfz) * p[LKYC];
    double SHy = (p[PHY1] + p[PHY2] * dfz) * p[LHY] + (Kyg0 * gs - SVg) / nz(Kya);
    double ay = ta + SHy;
    double Ey = fmin1((p[PEY1] + p[PEY2] * dfz) * (1.0 + p[PEY5] * gs * gs - (p[PEY3] + p[PEY4] * gs) * sgn(ay))
                      * p[LEY]);
    double Fy0 = mfx(ay, By, Cy, Dy, Ey) + SVy;
    double Byk = ((p[RBY1] + p[RBY4] * g2) * cos_atan(p[RBY2] * (ta - p[RBY3])) * p[LYKA]);
    double Eyk = fmin1(p[REY1] + p[REY2] * dfz);
    double Gyk = weight(kappa, p[RHY1] + p[RHY2] * dfz, Byk, p[RCY1], Eyk);
    double DVyk = (muy * Fz * (p[RVY1] + p[RVY2] * dfz + p[RVY3] * gs) * cos_atan(p[RVY4] * ta));
    double SVyk = DVyk * sin(p[RVY5] * atan(p[RVY6] * kappa)) * p[LVYKA];
    Forces f = {Fx, Gyk * Fy0 + SVyk, Fy0, SVyk};
    return f;
}

/* one corner per call, ``reps`` passes over ``n`` inputs (Fz, kappa, tan alpha, sin gamma);
   the first pass's outputs into out; returns a sum so that nothing is optimised away */
double loop1(const double *p, const double *in, int64_t n, int64_t reps, double *out) {
    double s = 0.0;
    for (int64_t r = 0; r < reps; r++)
        for (int64_t i = 0; i < n; i++) {
            Forces f = combined(p, in[4 * i], in[4 * i + 1], in[4 * i + 2], in[4 * i + 3], 1.0);
            s += f.fx + f.fy;
            if (r == 0) {
                out[4 * i] = f.fx; out[4 * i + 1] = f.fy; out[4 * i + 2] = f.fy0; out[4 * i + 3] = f.svyk;
            }
        }
    return s;
}

/* four corners (four consecutive inputs) in one vectorized pass */
static void combined4(const double *p, const double *in, double *restrict out) {
    #pragma omp simd simdlen(4)
    for (int l = 0; l < 4; l++) {
        Forces f = combined(p, in[4 * l], in[4 * l + 1], in[4 * l + 2], in[4 * l + 3], 1.0);
        out[4 * l] = f.fx; out[4 * l + 1] = f.fy; out[4 * l + 2] = f.fy0; out[4 * l + 3] = f.svyk;
    }
}

/* the same passes as loop1, four corners at a time */
double loop4(const double *p, const double *in, int64_t n, int64_t reps, double *out) {
    double s = 0.0, o[16];
    for (int64_t r = 0; r < reps; r++)
        for (int64_t i = 0; i + 4 <= n; i += 4) {
            combined4(p, in + 4 * i, o);
            for (int l = 0; l < 4; l++) s += o[4 * l] + o[4 * l + 1];
            if (r == 0)
                for (int k = 0; k < 16; k++) out[4 * i + k] = o[k];
        }
    return s;
}

/* one evaluation's four corners, one vectorized pass per call: the parameters are loaded
   again at each call, as they would be at each evaluation of the core */
void once4(const double *p, const double *in, double *out) {
    combined4(p, in, out);
}
