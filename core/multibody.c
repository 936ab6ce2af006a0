/*
 * multibody.c: kinematics, residual and exact derivatives of the planar skier tree (the
 * equations and the derivative identities are written out in multibody.h).
 *
 * Evaluation is body-major: for every body (and every contact point) the path from the trunk down
 * to it is walked once, bottom-up, collecting for each rotational ancestor j the relative vector
 * rel_j = p - o_j and the weighted sums W_j and S_j; the body then contributes to every residual
 * row on its path (plus the two translational rows) and, for derivatives, to every column on its
 * path. This gives O(bodies x depth^2) work and touches exactly the structural nonzeros.
 */
#include "multibody.h"

#include <math.h>
#include <string.h>

static inline double cross2(const double r[2], const double f[2])
{
    return r[0] * f[1] - r[1] * f[0];
}

static inline double dot2(const double a[2], const double b[2])
{
    return a[0] * b[0] + a[1] * b[1];
}

/* the body moved by ski joint j (1..8) of ski `side` (0 right, 1 left) */
static int ski_body(int side, int j)
{
    return (side ? LO_B_SKI_L : LO_B_SKI_R) + j - 1;
}

void lo_mb_geom_skier(const lo_mb_skier_dims *d, lo_mb_geom *g)
{
    memset(g, 0, sizeof(*g));
    lo_mb_body *b = g->body;
    b[LO_B_TRUNK] = (lo_mb_body){.parent = -1,
                                 .sign = 1,
                                 .cm = {d->trunk_cm[0], d->trunk_cm[1]},
                                 .mass = d->trunk_mass,
                                 .inertia = d->trunk_inertia,
                                 .distal = {0, d->trunk_length}};
    for (int side = 0; side < 2; side++) {
        int th = side ? LO_B_THIGH_L : LO_B_THIGH_R;
        b[th] = (lo_mb_body){.parent = LO_B_TRUNK,
                             .sign = 1,
                             .cm = {d->thigh_cm[0], d->thigh_cm[1]},
                             .mass = d->thigh_mass,
                             .inertia = d->thigh_inertia,
                             .distal = {0, -d->thigh_length}};
        b[th + 1] = (lo_mb_body){.parent = th,
                                 .sign = 1,
                                 .joint = {0, -d->thigh_length},
                                 .cm = {d->shank_cm[0], d->shank_cm[1]},
                                 .mass = d->shank_mass,
                                 .inertia = d->shank_inertia,
                                 .distal = {0, -d->shank_length}};
        b[th + 2] = (lo_mb_body){.parent = th + 1,
                                 .sign = 1,
                                 .joint = {0, -d->shank_length},
                                 .cm = {d->foot_cm[0], d->foot_cm[1]},
                                 .mass = d->foot_mass,
                                 .inertia = d->foot_inertia,
                                 .distal = {d->foot_toe[0], d->foot_toe[1]}};
        int foot = th + 2;
        double L = d->ski_seg_length;
        for (int j = 1; j <= 8; j++) {
            lo_mb_body *s = &b[ski_body(side, j)];
            int tail = j <= 4; /* tail-side joint: the child is the tail-side segment j */
            s->sign = tail ? -1 : 1;
            int seg = tail ? j : j + 1; /* 1..9 */
            s->mass = d->ski_seg_mass[seg - 1];
            s->inertia = s->mass * L * L / 12;
            s->cm[0] = tail ? -0.5 * L : 0.5 * L;
            s->cm[1] = d->ski_seg_cm_y;
            s->distal[0] = tail ? -L : L;
            if (j == 4 || j == 5) {
                s->parent = foot;
                s->joint[0] = d->ski_center_x + (tail ? -0.5 * L : 0.5 * L);
                s->joint[1] = d->ski_base_y;
            } else {
                s->parent = ski_body(side, tail ? j + 1 : j - 1);
                s->joint[0] = tail ? -L : L;
            }
        }
        /* contact points: segment 1..9 at the midpoint of its base */
        for (int seg = 1; seg <= 9; seg++) {
            lo_mb_contact *c = &g->contact[side * 9 + seg - 1];
            if (seg == 5) {
                c->body = foot;
                c->r[0] = d->ski_center_x;
                c->r[1] = d->ski_base_y;
            } else if (seg < 5) {
                c->body = ski_body(side, seg);
                c->r[0] = -0.5 * L;
            } else {
                c->body = ski_body(side, seg - 1);
                c->r[0] = 0.5 * L;
            }
        }
    }
    g->gravity[0] = d->gravity[0];
    g->gravity[1] = d->gravity[1];
}

void lo_mb_init(lo_mb *mb, const lo_mb_geom *g)
{
    memset(mb, 0, sizeof(*mb));
    mb->g = *g;
    /* a topological order: parents before children (the tail-side ski segments are numbered
     * against the chain direction) */
    int n = 0, done[LO_MB_NBODY] = {0};
    while (n < LO_MB_NBODY) {
        int progress = 0;
        for (int b = 0; b < LO_MB_NBODY; b++) {
            int par = g->body[b].parent;
            if (done[b] || (par >= 0 && !done[par])) continue;
            done[b] = 1;
            mb->order[n++] = b;
            progress = 1;
        }
        if (!progress) break; /* a cycle: geometry invalid, leave the rest out */
    }
    for (int ib = 0; ib < n; ib++) {
        int b = mb->order[ib];
        int par = g->body[b].parent;
        if (par < 0) {
            mb->depth[b] = 1;
            mb->chain[b][0] = b + 2;
        } else {
            mb->depth[b] = mb->depth[par] + 1;
            memcpy(mb->chain[b], mb->chain[par], sizeof(mb->chain[b]));
            mb->chain[b][mb->depth[b] - 1] = b + 2;
        }
        for (int a = b; a >= 0; a = g->body[a].parent)
            mb->in_subtree[a][b] = 1;
    }
    for (int k = 0; k < LO_MB_NQ; k++)
        mb->related[k][k] = 1;
    for (int b = 0; b < LO_MB_NBODY; b++)
        for (int i = 0; i < mb->depth[b]; i++) {
            int j = mb->chain[b][i];
            mb->related[j][b + 2] = mb->related[b + 2][j] = 1;
            mb->related[0][j] = mb->related[j][0] = 1;
            mb->related[1][j] = mb->related[j][1] = 1;
        }
}

int lo_mb_row_depends(const lo_mb *mb, int k, int j, int block)
{
    if (j >= 2) return mb->related[k][j];
    /* translational columns */
    if (block == 0) return j == 1; /* only through the snow force's height dependence */
    if (block == 1) return 1;      /* snow force's velocity dependence */
    return k >= 2 || k == j;       /* mass matrix: M01 = 0 */
}

static inline void rotate(const double cs[2], const double r[2], double out[2])
{
    out[0] = cs[0] * r[0] - cs[1] * r[1];
    out[1] = cs[1] * r[0] + cs[0] * r[1];
}

void lo_mb_kinematics(lo_mb *mb, const double *q, const double *qd, const double *qdd)
{
    const lo_mb_geom *g = &mb->g;
    for (int ib = 0; ib < LO_MB_NBODY; ib++) {
        int b = mb->order[ib];
        const lo_mb_body *bd = &g->body[b];
        int c = b + 2, par = bd->parent;
        double s = bd->sign, acc = qdd ? qdd[c] : 0;
        if (par < 0) {
            mb->theta[b] = s * q[c];
            mb->omega[b] = s * qd[c];
            mb->alpha[b] = s * acc;
            mb->o[b][0] = q[0];
            mb->o[b][1] = q[1];
            mb->vo[b][0] = qd[0];
            mb->vo[b][1] = qd[1];
            mb->ao[b][0] = qdd ? qdd[0] : 0;
            mb->ao[b][1] = qdd ? qdd[1] : 0;
        } else {
            double w[2], wp, om = mb->omega[par], al = mb->alpha[par];
            rotate(mb->rot[par], bd->joint, w);
            mb->theta[b] = mb->theta[par] + s * q[c];
            mb->omega[b] = om + s * qd[c];
            mb->alpha[b] = al + s * acc;
            for (int x = 0; x < 2; x++) {
                wp = x == 0 ? -w[1] : w[0];
                mb->o[b][x] = mb->o[par][x] + w[x];
                mb->vo[b][x] = mb->vo[par][x] + om * wp;
                mb->ao[b][x] = mb->ao[par][x] + al * wp - om * om * w[x];
            }
        }
        mb->rot[b][0] = cos(mb->theta[b]);
        mb->rot[b][1] = sin(mb->theta[b]);
        double w[2], om = mb->omega[b], al = mb->alpha[b];
        rotate(mb->rot[b], bd->cm, w);
        mb->p[b][0] = mb->o[b][0] + w[0];
        mb->p[b][1] = mb->o[b][1] + w[1];
        mb->v[b][0] = mb->vo[b][0] - om * w[1];
        mb->v[b][1] = mb->vo[b][1] + om * w[0];
        mb->a[b][0] = mb->ao[b][0] - al * w[1] - om * om * w[0];
        mb->a[b][1] = mb->ao[b][1] + al * w[0] - om * om * w[1];
    }
    for (int i = 0; i < LO_MB_NCONTACT; i++) {
        int b = g->contact[i].body;
        double w[2], om = mb->omega[b];
        rotate(mb->rot[b], g->contact[i].r, w);
        mb->cp[i][0] = mb->o[b][0] + w[0];
        mb->cp[i][1] = mb->o[b][1] + w[1];
        mb->cv[i][0] = mb->vo[b][0] - om * w[1];
        mb->cv[i][1] = mb->vo[b][1] + om * w[0];
    }
}

/* Path sums of one point of body b (w_last = world vector from o_b to the point): per level i of
 * b's chain (coordinate chain[b][i]): rel = p - o_j, W = sum omega_a w_a, S = sum (-alpha_a w_a -
 * omega_a^2 perp(w_a)) over the path bodies a from body(j) down to b. */
typedef struct path_sums {
    int n;
    double rel[LO_MB_MAXDEPTH][2], W[LO_MB_MAXDEPTH][2], S[LO_MB_MAXDEPTH][2];
} path_sums;

static void path_collect(const lo_mb *mb, int b, const double w_last[2], path_sums *ps)
{
    double r0 = 0, r1 = 0, W0 = 0, W1 = 0, S0 = 0, S1 = 0, w0 = w_last[0], w1 = w_last[1];
    int a = b;
    ps->n = mb->depth[b];
    for (int i = ps->n - 1; i >= 0; i--) {
        double om = mb->omega[a], al = mb->alpha[a], om2 = om * om;
        r0 += w0;
        r1 += w1;
        W0 += om * w0;
        W1 += om * w1;
        S0 += -al * w0 + om2 * w1;
        S1 += -al * w1 - om2 * w0;
        ps->rel[i][0] = r0;
        ps->rel[i][1] = r1;
        ps->W[i][0] = W0;
        ps->W[i][1] = W1;
        ps->S[i][0] = S0;
        ps->S[i][1] = S1;
        int par = mb->g.body[a].parent;
        if (par >= 0) {
            w0 = mb->o[a][0] - mb->o[par][0];
            w1 = mb->o[a][1] - mb->o[par][1];
        }
        a = par;
    }
}

static inline void jadd(lo_mb_jac *jac, int blk, int r, int c, double v)
{
    if (!jac->val[blk]) return;
    int slot = jac->map[blk][r * LO_MB_NQ + c];
    if (slot < 0) {
        if (v != 0) jac->misses++;
        return;
    }
    jac->val[blk][slot] += v;
}

/* partials of a contact force w.r.t. q_j and qd_j for path level i; translational columns are
 * handled by the callers */
static inline void force_partials(const lo_mb_force *F, const path_sums *ps, int i, double sj,
                                  double dFq[2], double dFqd[2])
{
    double dy = sj * ps->rel[i][0]; /* dy/dq_j = s_j perp(rel)_y */
    double dvx = -sj * ps->W[i][0], dvy = -sj * ps->W[i][1];
    double evx = -sj * ps->rel[i][1], evy = sj * ps->rel[i][0]; /* dv/dqd_j = s_j perp(rel) */
    dFq[0] = F->dfx_dy * dy + F->dfx_dvx * dvx + F->dfx_dvy * dvy;
    dFq[1] = F->dfy_dy * dy + F->dfy_dvx * dvx + F->dfy_dvy * dvy;
    dFqd[0] = F->dfx_dvx * evx + F->dfx_dvy * evy;
    dFqd[1] = F->dfy_dvx * evx + F->dfy_dvy * evy;
}

void lo_mb_dynamics(lo_mb *mb, const lo_mb_force *F, double *res, lo_mb_jac *jac)
{
    const lo_mb_geom *g = &mb->g;
    const double *gv = g->gravity;
    path_sums ps;
    memset(res, 0, LO_MB_NQ * sizeof(double));

    for (int b = 0; b < LO_MB_NBODY; b++) {
        const lo_mb_body *bd = &g->body[b];
        double m = bd->mass, I = bd->inertia, A[2] = {mb->a[b][0] - gv[0], mb->a[b][1] - gv[1]};
        double w[2] = {mb->p[b][0] - mb->o[b][0], mb->p[b][1] - mb->o[b][1]};
        int n = mb->depth[b];
        const int *ch = mb->chain[b];
        res[0] += m * A[0];
        res[1] += m * A[1];
        path_collect(mb, b, w, &ps);
        for (int ik = 0; ik < n; ik++) {
            int k = ch[ik];
            double sk = g->body[k - 2].sign;
            res[k] += sk * (m * cross2(ps.rel[ik], A) + I * mb->alpha[b]);
        }
        if (!jac) continue;
        /* translational rows */
        jadd(jac, 2, 0, 0, m);
        jadd(jac, 2, 1, 1, m);
        for (int i = 0; i < n; i++) {
            int j = ch[i];
            double sj = g->body[j - 2].sign;
            for (int x = 0; x < 2; x++) {
                double prel = x == 0 ? -ps.rel[i][1] : ps.rel[i][0];
                jadd(jac, 0, x, j, m * sj * ps.S[i][x]);
                jadd(jac, 1, x, j, -2 * m * sj * ps.W[i][x]);
                jadd(jac, 2, x, j, m * sj * prel);
            }
        }
        /* rotational rows on the path */
        for (int ik = 0; ik < n; ik++) {
            int k = ch[ik];
            double sk = g->body[k - 2].sign;
            const double *rk = ps.rel[ik];
            jadd(jac, 2, k, 0, -sk * m * rk[1]);
            jadd(jac, 2, k, 1, sk * m * rk[0]);
            for (int i = 0; i < n; i++) {
                int j = ch[i], deep = i > ik ? i : ik;
                double sj = g->body[j - 2].sign;
                double drel[2] = {-sj * ps.rel[deep][1], sj * ps.rel[deep][0]};
                double dA[2] = {sj * ps.S[i][0], sj * ps.S[i][1]};
                double dAd[2] = {-2 * sj * ps.W[i][0], -2 * sj * ps.W[i][1]};
                jadd(jac, 0, k, j, sk * m * (cross2(drel, A) + cross2(rk, dA)));
                jadd(jac, 1, k, j, sk * m * cross2(rk, dAd));
                jadd(jac, 2, k, j, sk * sj * (m * dot2(rk, ps.rel[i]) + I));
            }
        }
    }

    for (int c = 0; c < LO_MB_NCONTACT; c++) {
        const lo_mb_force *Fc = &F[c];
        int b = g->contact[c].body;
        double w[2] = {mb->cp[c][0] - mb->o[b][0], mb->cp[c][1] - mb->o[b][1]};
        int n = mb->depth[b];
        const int *ch = mb->chain[b];
        res[0] -= Fc->f[0];
        res[1] -= Fc->f[1];
        path_collect(mb, b, w, &ps);
        for (int ik = 0; ik < n; ik++) {
            int k = ch[ik];
            double sk = g->body[k - 2].sign;
            res[k] -= sk * cross2(ps.rel[ik], Fc->f);
        }
        if (!jac) continue;
        double dFdy[2] = {Fc->dfx_dy, Fc->dfy_dy};
        double dFdvx[2] = {Fc->dfx_dvx, Fc->dfy_dvx}, dFdvy[2] = {Fc->dfx_dvy, Fc->dfy_dvy};
        for (int x = 0; x < 2; x++) {
            jadd(jac, 0, x, 1, -dFdy[x]);
            jadd(jac, 1, x, 0, -dFdvx[x]);
            jadd(jac, 1, x, 1, -dFdvy[x]);
        }
        double dFq[LO_MB_MAXDEPTH][2], dFqd[LO_MB_MAXDEPTH][2];
        for (int i = 0; i < n; i++) {
            int j = ch[i];
            force_partials(Fc, &ps, i, g->body[j - 2].sign, dFq[i], dFqd[i]);
            for (int x = 0; x < 2; x++) {
                jadd(jac, 0, x, j, -dFq[i][x]);
                jadd(jac, 1, x, j, -dFqd[i][x]);
            }
        }
        for (int ik = 0; ik < n; ik++) {
            int k = ch[ik];
            double sk = g->body[k - 2].sign;
            const double *rk = ps.rel[ik];
            jadd(jac, 0, k, 1, -sk * cross2(rk, dFdy));
            jadd(jac, 1, k, 0, -sk * cross2(rk, dFdvx));
            jadd(jac, 1, k, 1, -sk * cross2(rk, dFdvy));
            for (int i = 0; i < n; i++) {
                int j = ch[i], deep = i > ik ? i : ik;
                double sj = g->body[j - 2].sign;
                double drel[2] = {-sj * ps.rel[deep][1], sj * ps.rel[deep][0]};
                jadd(jac, 0, k, j, -sk * (cross2(drel, Fc->f) + cross2(rk, dFq[i])));
                jadd(jac, 1, k, j, -sk * cross2(rk, dFqd[i]));
            }
        }
    }
}

void lo_mb_reaction(const lo_mb *mb, int root, const lo_mb_force *F, double out[2], double *dF_dq,
                    double *dF_dqd, double *dF_dqdd)
{
    const lo_mb_geom *g = &mb->g;
    const double *gv = g->gravity;
    path_sums ps;
    int derivs = dF_dq && dF_dqd && dF_dqdd;
    out[0] = out[1] = 0;
    if (derivs)
        for (int i = 0; i < 2 * LO_MB_NQ; i++)
            dF_dq[i] = dF_dqd[i] = dF_dqdd[i] = 0;
    for (int b = 0; b < LO_MB_NBODY; b++) {
        if (!mb->in_subtree[root][b]) continue;
        double m = mb->g.body[b].mass;
        out[0] += m * (mb->a[b][0] - gv[0]);
        out[1] += m * (mb->a[b][1] - gv[1]);
        if (!derivs) continue;
        double w[2] = {mb->p[b][0] - mb->o[b][0], mb->p[b][1] - mb->o[b][1]};
        path_collect(mb, b, w, &ps);
        dF_dqdd[0 * LO_MB_NQ + 0] += m;
        dF_dqdd[1 * LO_MB_NQ + 1] += m;
        for (int i = 0; i < ps.n; i++) {
            int j = mb->chain[b][i];
            double sj = g->body[j - 2].sign;
            for (int x = 0; x < 2; x++) {
                double prel = x == 0 ? -ps.rel[i][1] : ps.rel[i][0];
                dF_dq[x * LO_MB_NQ + j] += m * sj * ps.S[i][x];
                dF_dqd[x * LO_MB_NQ + j] += -2 * m * sj * ps.W[i][x];
                dF_dqdd[x * LO_MB_NQ + j] += m * sj * prel;
            }
        }
    }
    for (int c = 0; c < LO_MB_NCONTACT; c++) {
        int b = g->contact[c].body;
        if (!mb->in_subtree[root][b]) continue;
        const lo_mb_force *Fc = &F[c];
        out[0] -= Fc->f[0];
        out[1] -= Fc->f[1];
        if (!derivs) continue;
        double w[2] = {mb->cp[c][0] - mb->o[b][0], mb->cp[c][1] - mb->o[b][1]};
        path_collect(mb, b, w, &ps);
        double dFdy[2] = {Fc->dfx_dy, Fc->dfy_dy};
        double dFdvx[2] = {Fc->dfx_dvx, Fc->dfy_dvx}, dFdvy[2] = {Fc->dfx_dvy, Fc->dfy_dvy};
        for (int x = 0; x < 2; x++) {
            dF_dq[x * LO_MB_NQ + 1] -= dFdy[x];
            dF_dqd[x * LO_MB_NQ + 0] -= dFdvx[x];
            dF_dqd[x * LO_MB_NQ + 1] -= dFdvy[x];
        }
        for (int i = 0; i < ps.n; i++) {
            int j = mb->chain[b][i];
            double sj = g->body[j - 2].sign, dFq[2], dFqd[2];
            force_partials(Fc, &ps, i, sj, dFq, dFqd);
            for (int x = 0; x < 2; x++) {
                dF_dq[x * LO_MB_NQ + j] -= dFq[x];
                dF_dqd[x * LO_MB_NQ + j] -= dFqd[x];
            }
        }
    }
}

void lo_mb_energy(const lo_mb *mb, double *kinetic, double *potential)
{
    double T = 0, V = 0;
    for (int b = 0; b < LO_MB_NBODY; b++) {
        const lo_mb_body *bd = &mb->g.body[b];
        T += 0.5 * bd->mass * dot2(mb->v[b], mb->v[b]) +
             0.5 * bd->inertia * mb->omega[b] * mb->omega[b];
        V -= bd->mass * dot2(mb->g.gravity, mb->p[b]);
    }
    *kinetic = T;
    *potential = V;
}

void lo_mb_point(const lo_mb *mb, int b, const double r[2], double out[2])
{
    double w[2];
    rotate(mb->rot[b], r, w);
    out[0] = mb->o[b][0] + w[0];
    out[1] = mb->o[b][1] + w[1];
}
