/*
 * mumps_trace.c: an LD_PRELOAD library that times every call IPOPT makes into MUMPS (dmumps_c)
 * and prints what MUMPS reports about it, so a solve's linear algebra can be measured without
 * touching IPOPT: how many analyses, factorisations and solves, the CPU each took, the ordering
 * MUMPS chose, the fill (entries in the factors), the flops, delayed pivots, negative pivots
 * (the inertia IPOPT checks), and every factorisation that failed for lack of workspace
 * (INFO(1) -8/-9: IPOPT then raises mumps_mem_percent and factorises again).
 *
 *   LD_PRELOAD=build/bench/libmumps_trace.so MUMPS_TRACE=1 landopt solve job.json ...
 *
 * One line per analysis and factorisation goes to stdout, the FILE that IPOPT's console journal
 * writes to, so the lines fall between IPOPT's iteration lines (print_level 5) in the order they
 * happened: the factorisations printed after iteration k's line are those of step k (inertia
 * corrections are repeated factorisations of the same pattern). With MUMPS_TRACE=2 the solves
 * (back-substitutions) get a line each too. At exit a summary line per call kind ("mumps_trace
 * total") gives counts and CPU seconds. bench/bench_solve.sh --trace reads these lines.
 *
 * Fields (MUMPS 5.5 user guide, section 6): INFOG(7) ordering used (0 AMD, 2 AMF, 3 SCOTCH,
 * 4 PORD, 5 METIS, 6 QAMD), INFOG(20) estimated entries in the factors, INFOG(29) entries after
 * factorisation, INFOG(12) negative pivots, INFOG(13) delayed pivots, RINFOG(1) estimated and
 * RINFOG(3) actual flops of the elimination, INFOG(17) estimated working memory [MB], ICNTL(14)
 * the workspace percent in force. Times: CLOCK_PROCESS_CPUTIME_ID (user + system) and wall.
 * Measurement only: nothing of landopt links this file.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <dmumps_c.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static void (*real_dmumps_c)(DMUMPS_STRUC_C *);
static int trace_level = -1;

enum { K_ANA, K_FAC, K_SOL, K_OTHER, K_N };
static const char *kind_name[K_N] = {"analysis", "factorization", "solve", "other"};
static long n_calls[K_N], n_failed_fac;
static double cpu_sum[K_N], wall_sum[K_N];

static double clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void summary(void)
{
    for (int k = 0; k < K_N; k++)
        if (n_calls[k])
            fprintf(stdout, "mumps_trace total %s calls %ld cpu_s %.3f wall_s %.3f%s\n",
                    kind_name[k], n_calls[k], cpu_sum[k], wall_sum[k],
                    k == K_FAC && n_failed_fac ? " (some failed, see INFO1)" : "");
    if (n_failed_fac) fprintf(stdout, "mumps_trace total failed_factorizations %ld\n", n_failed_fac);
    fflush(stdout);
}

void dmumps_c(DMUMPS_STRUC_C *id)
{
    if (!real_dmumps_c) {
        real_dmumps_c = (void (*)(DMUMPS_STRUC_C *))dlsym(RTLD_NEXT, "dmumps_c");
        const char *e = getenv("MUMPS_TRACE");
        trace_level = e ? atoi(e) : 1;
        atexit(summary);
    }
    int job = id->job;
    int kind = job == 1 ? K_ANA : job == 2 ? K_FAC : job == 3 ? K_SOL : K_OTHER;
    double c0 = clock_s(CLOCK_PROCESS_CPUTIME_ID), w0 = clock_s(CLOCK_MONOTONIC);
    real_dmumps_c(id);
    double dc = clock_s(CLOCK_PROCESS_CPUTIME_ID) - c0, dw = clock_s(CLOCK_MONOTONIC) - w0;
    n_calls[kind]++;
    cpu_sum[kind] += dc;
    wall_sum[kind] += dw;
    if (trace_level <= 0) return;
    if (kind == K_ANA)
        fprintf(stdout,
                "mumps_trace analysis n %d nz %d ordering %d est_factor_entries %d "
                "est_flops %.3e est_mem_mb %d info1 %d cpu_s %.4f\n",
                id->n, id->nz, id->infog[6], id->infog[19], id->rinfog[0], id->infog[16],
                id->info[0], dc);
    else if (kind == K_FAC) {
        if (id->info[0] < 0) n_failed_fac++;
        fprintf(stdout,
                "mumps_trace factorization info1 %d factor_entries %d flops %.3e neg_pivots %d "
                "delayed %d mem_percent %d cpu_s %.4f wall_s %.4f\n",
                id->info[0], id->infog[28], id->rinfog[2], id->infog[11], id->infog[12],
                id->icntl[13], dc, dw);
    } else if (kind == K_SOL && trace_level >= 2)
        fprintf(stdout, "mumps_trace solve nrhs %d cpu_s %.5f\n", id->nrhs, dc);
}
