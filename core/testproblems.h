/*
 * testproblems.h: two small, real DAEs in the form of ocp.h, for tests, benchmarks and the
 * daemon's selftest process: a torque-driven pendulum and a mass hanging from one Hill-type
 * muscle. They exercise the same machinery as the skier (implicit dynamics, sparse Jacobians,
 * activation dynamics, bounds) at a size where a solve takes milliseconds.
 *
 * Pendulum: x = [theta (rad, from hanging down, ccw), omega (rad/s)], u = [torque / tmax],
 *   f0 = omega - dtheta/dt                                       [rad/s]
 *   f1 = m l^2 domega/dt + m g l sin(theta) + d omega - tmax u   [N m]
 * With g = 0 and d = 0 it is the double integrator I theta'' = tmax u, whose minimum-effort
 * move between two rest states has the closed form u(t) = (6/T^2)(1 - 2t/T) I/tmax (theta
 * from 0 to 1 in time T), and its backward-Euler discretisation has a closed form too (the
 * tests use both).
 *
 * Muscle: a point mass m hanging at depth y below the ceiling from one muscle-tendon unit of
 * length Lm = y. x = [y (m), v (m/s), a (-), lce (Lceopt)], u = [e (-), excitation in 0..1]:
 *   f0 = v - dy/dt                                          [m/s]
 *   f1 = m dv/dt - m g + Fmax F_SEE                         [N]
 *   f2 = da/dt - (e - a)(c1 e + c2)                          [1/s]  He et al. 1991,
 *                                                            c2 = 1/Tdeact, c1 = 1/Tact - c2
 *   f3 = F_SEE - a F_L(lce) F_V(lcedot) - F_PEE(lce) - b lcedot/vmax   [Fmax]
 * with F_SEE = kse s^2 for the tendon stretch s = (Lm - Ls)/Lceopt - lce > 0 (0 otherwise),
 * F_PEE = kpe (lce - 1)^2 for lce > 1, F_L = exp(-((lce - 1)/W)^2) (Gaussian force-length, as
 * in gait2d) and F_V(w) = 1 + 0.8 (2/pi) atan(4 w/vmax), a smooth monotone stand-in for Hill's
 * force-velocity curve (a test problem, not a muscle model: core/muscle.c is the real one).
 * The damping b keeps df3/dlcedot away from zero when a = 0.
 *
 * Both DAEs borrow their parameter struct as ctx: it must outlive the lo_dae. The patterns are
 * static and shared.
 */
#ifndef LO_TESTPROBLEMS_H
#define LO_TESTPROBLEMS_H

#include "lo_error.h"
#include "ocp.h"

typedef struct lo_pendulum {
    double mass;    /* point mass [kg] */
    double length;  /* rod length [m] */
    double gravity; /* [m/s^2] */
    double damping; /* joint damping d [N m s/rad] */
    double tmax;    /* torque for u = 1 [N m] */
} lo_pendulum;

/* m = 1 kg, l = 1 m, g = 9.81 m/s^2, d = 0, tmax = 20 N m. */
void lo_pendulum_default(lo_pendulum *p);
/* Fills dae (nx = 2, nu = 1, nf = 2); ctx = p (borrowed). */
int lo_pendulum_dae(lo_pendulum *p, lo_dae *dae, lo_error *err);

typedef struct lo_test_muscle {
    double mass;    /* hanging mass [kg] */
    double gravity; /* [m/s^2] */
    double fmax;    /* maximal isometric force [N] */
    double lceopt;  /* optimal fibre length [m] */
    double width;   /* force-length width W [Lceopt] */
    double slack;   /* tendon slack length Ls [m] */
    double kse;     /* tendon stiffness [Fmax / Lceopt^2] */
    double kpe;     /* parallel elastic stiffness [Fmax / Lceopt^2] */
    double vmax;    /* maximal shortening velocity [Lceopt/s] */
    double tact;    /* activation time constant [s] */
    double tdeact;  /* deactivation time constant [s] */
    double damping; /* b [Fmax] at lcedot = vmax */
} lo_test_muscle;

/* 10 kg on a 1000 N muscle, Lceopt 0.1 m, Ls 0.2 m, tendon force Fmax at 4 % strain. */
void lo_test_muscle_default(lo_test_muscle *p);
/* Fills dae (nx = 4, nu = 1, nf = 4); ctx = p (borrowed). */
int lo_test_muscle_dae(lo_test_muscle *p, lo_dae *dae, lo_error *err);
/* Static equilibrium of the fibre at depth y [m] and activation a: *lce [Lceopt] with
 * f3 = 0 at lcedot = 0 (bisection; LO_ENOCONV if no root in 0.2..2). */
int lo_test_muscle_equilibrium(const lo_test_muscle *p, double y, double a, double *lce);

#endif
