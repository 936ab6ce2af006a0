/*
 * ocp_grid.c: the time grids of the collocation (ocp.h).
 *
 * A landing is smooth before touchdown and after the impact has settled, and fast in the 50 ms
 * after touchdown, where the ACL force peaks (Heinrich et al. 2020, fig. 4). Solve time is
 * iterations x nodes x factorisation cost (DESIGN.md section 5), so the grid puts nodes where
 * the motion needs them: a node density that is `factor` times higher inside a window [ta, tb]
 * than outside. Nodes sit at equal steps of the cumulative density C(t) = integral rho dt, which
 * is piecewise linear, so its inverse is exact and the steps are h_out = factor h_in, changing
 * only where a node interval straddles a window edge. Times in seconds.
 */
#include <math.h>

#include "ocp.h"

static int check_grid(double t0, double t1, int n, const double *t, lo_error *err)
{
    if (!t) return lo_error_set(err, LO_EINVAL, "", "no output array for the grid");
    if (n < 2 || n > LO_OCP_MAX_NODES)
        return lo_error_set(err, LO_EINVAL, "/nodes", "the grid needs 2..%d nodes, not %d",
                            LO_OCP_MAX_NODES, n);
    if (!isfinite(t0) || !isfinite(t1) || !(t1 > t0))
        return lo_error_set(err, LO_EINVAL, "/t1", "the grid end t1 = %g must be after t0 = %g", t1,
                            t0);
    return 0;
}

int lo_ocp_grid_uniform(double t0, double t1, int n, double *t, lo_error *err)
{
    int rc = check_grid(t0, t1, n, t, err);
    if (rc) return rc;
    for (int k = 0; k < n; k++)
        t[k] = t0 + (t1 - t0) * (double)k / (double)(n - 1);
    t[n - 1] = t1;
    return 0;
}

int lo_ocp_grid_refined(double t0, double t1, int n, double ta, double tb, double factor, double *t,
                        lo_error *err)
{
    int rc = check_grid(t0, t1, n, t, err);
    if (rc) return rc;
    if (!isfinite(factor) || factor < 1.0 || factor > 100.0)
        return lo_error_set(err, LO_EINVAL, "/touchdown_refine",
                            "the refinement factor must be in [1, 100], not %g", factor);
    if (!isfinite(ta) || !isfinite(tb) || tb < ta)
        return lo_error_set(err, LO_EINVAL, "/touchdown_refine",
                            "the refinement window [%g, %g] s is empty or not finite", ta, tb);
    double a = fmin(fmax(ta, t0), t1), b = fmin(fmax(tb, t0), t1);
    /* cumulative density at the breakpoints t0, a, b, t1 */
    double ca = a - t0, cb = ca + factor * (b - a), ctot = cb + (t1 - b);
    for (int k = 0; k < n; k++) {
        double c = ctot * (double)k / (double)(n - 1);
        if (c <= ca)
            t[k] = t0 + c;
        else if (c <= cb)
            t[k] = a + (c - ca) / factor;
        else
            t[k] = b + (c - cb);
    }
    t[0] = t0;
    t[n - 1] = t1;
    return 0;
}
