/*
 * ocp_internal.h: the inside of an lo_ocp, shared by the files that implement ocp.h (ocp.c: the
 * transcription, objective and Jacobian; ocp_hessian.c: the Hessian of the Lagrangian). Not a
 * public header: nothing outside core/ocp*.c includes it.
 */
#ifndef LO_OCP_INTERNAL_H
#define LO_OCP_INTERNAL_H

#include "ocp.h"

enum term_kind { TERM_TRACK, TERM_EFFORT, TERM_NODE, TERM_REG_DU, TERM_REG_XDOT };

typedef struct ocp_term {
    char name[LO_OCP_TERM_NAME_MAX];
    int kind;        /* enum term_kind */
    double weight;   /* user weight [-] */
    double scale;    /* the fixed normalisation, e.g. 1/(ns T) */
    int nv;          /* listed variables */
    int *vars;       /* [nv] */
    double *data;    /* tracking: [nv * n] */
    double *isigma2; /* tracking: [nv] 1/sigma^2 */
    double *wq;      /* node cost: [n] quadrature weight of interval i (wq[0] unused) [s] */
    lo_node_cost_fn g;
    void *gctx;
    int *cost_rows; /* node cost: [ncost_rows] DAE rows whose variables bound g's dependence */
    int ncost_rows; /* 0: g may depend on every variable of the collocation point */
    lo_node_residual_fn res; /* node cost: g = 1/2 sum r_k^2 (lo_ocp_set_node_cost_residuals) */
    int nres;
} ocp_term;

/* The Jacobian of a block of constraint rows that depends on two neighbouring nodes (local
 * columns c < nv: the left node, else the right one) through a collocation point with weight cx
 * on the right node (ocp.c): the intervals' block (cx = 1 or 1/2, every DAE row) and node 0's
 * envelope (cx = 0 and a constant xdot: node 0's columns only, the declared initial rows). The local pattern is column-sorted, each entry once; the
 * maps take every DAE Jacobian entry to its one or two local positions (-1: none). */
typedef struct ocp_jblock {
    int nnz;
    int *row, *col; /* [nnz] local row (an interval's: the DAE row; node 0's: index into rows0) */
    int *drow;      /* [nnz] the DAE row of the entry (its row scaling) */
    int *mx_cur, *mx_prev;   /* [jx->nnz] */
    int *mxd_cur, *mxd_prev; /* [jxdot->nnz] */
    int *mu_cur, *mu_prev;   /* [ju->nnz] */
} ocp_jblock;

struct lo_ocp {
    lo_dae dae;
    int n, nx, nu, nf, nv;
    enum lo_ocp_scheme scheme;
    double cx;       /* weight of node i in the collocation point: 1 or 1/2 */
    double *t;       /* [n] */
    double *h;       /* [n] h[i] = t_i - t_{i-1}, h[0] = 0 */
    double *lo, *hi; /* [nvar] */
    int nterms;
    ocp_term terms[LO_OCP_MAX_TERMS];
    /* Jacobian: the interval block, and node 0's (lo_ocp_set_initial_rows) */
    ocp_jblock blk;
    ocp_jblock blk0;
    /* DAE rows whose envelope is imposed at node 0 (ocp.h, "Node 0"): f_r(x_0, xdot_lo, u_0) >= 0
     * at NLP row (n - 1) nf + k and f_r(x_0, xdot_hi, u_0) <= 0 at (n - 1) nf + n0 + k */
    int n0;
    int *rows0; /* [n0] */
    double *xd0; /* [2 nx] xdot_lo, then xdot_hi */
    double *gl, *gu; /* [ncon] constraint bounds (0 on the intervals' rows) */
    /* work arrays */
    double *pc;               /* [nv] collocation point [x_c, u_c] */
    double *xdc;              /* [nx] xdot_c */
    double *gpc;              /* [nv] objective gradient w.r.t. the collocation point */
    double *gxdc;             /* [nx] ... w.r.t. xdot_c */
    double *cgx, *cgxd, *cgu; /* node-cost callback gradients [nx], [nx], [nu] */
    double *fbuf;             /* [nf] */
    double *jxv, *jxdv, *juv; /* DAE Jacobian values */
    double *row_nom;  /* [nf] the DAE's nominal row sizes (1 without a nominal callback) */
    double *row_inv;  /* [nf] 1/row_nom when row scaling is on, else 1 */
    double *var_nom;  /* [nv] the DAE's nominal variable sizes */
    double *lam_s;    /* [nf] work: multipliers of the DAE residuals of one interval */
    lo_ocp_eval_stats stats;
    int hess_central;      /* lo_ocp_hess_set_fd: 1 central differences */
    int hess_gn;           /* lo_ocp_hess_set_node_cost: 1 Gauss-Newton for residual costs */
    struct ocp_hess *hess; /* Hessian pattern, colouring and work arrays (ocp_hessian.c); built
                              at the first lo_ocp_hess_* call, dropped when a term is added */
};

struct ocp_hess;
/* ocp_hessian.c: frees the Hessian's pattern and work arrays (NULL is a no-op). */
void lo_ocp_hess_free(struct ocp_hess *h);
/* Fills o->pc, o->xdc with the collocation point of interval i (1..n-1); returns its time (ocp.c). */
double lo_ocp_colloc_point(lo_ocp *o, const double *z, int i);
/* Fills o->pc, o->xdc with node 0's envelope point (x_0, xdot_lo, u_0) (side 0) or
 * (x_0, xdot_hi, u_0) (side 1); returns t_0 (ocp.c). */
double lo_ocp_initial_point(lo_ocp *o, const double *z, int side);

#endif
