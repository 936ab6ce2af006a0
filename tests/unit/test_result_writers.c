/*
 * test_result_writers.c: the result document's writers (CSV columns = series with a units line,
 * the OpenSim states header and the motion file's degrees, multi-stage prefixes; the OpenSim
 * files' reader rules are tests/unit/test_opensim_files.c), the summary on a
 * synthetic result with known peaks, RMSD and posture, the trajectory read-back used by warm
 * starts, and the JSON writer's exact round trip of doubles.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lo_test.h"
#include "model.h"
#include "result.h"
#include "tracking.h"

#define N  11
#define PI 3.14159265358979323846

static json_t *arr(double (*f)(double), double scale)
{
    json_t *a = json_array();
    for (int k = 0; k < N; k++)
        json_array_append_new(a, json_real(scale * f(-0.1 + 0.03 * k)));
    return a;
}
static double bump(double t)
{
    return exp(-pow((t - 0.02) / 0.03, 2));
} /* peak at node 4 */
static double bump2(double t)
{
    return exp(-pow((t - 0.05) / 0.03, 2));
} /* peak at node 5 */
static double lin(double t)
{
    return 0.2 + t;
}
static double lin2(double t)
{
    return 0.2 + t + 0.01;
} /* data offset 0.01 rad */
static double cst(double t)
{
    (void)t;
    return 40.0;
}

/* A synthetic single-solve result: time, every state and control (for the trajectory), and the
 * series the summary reads. */
static json_t *synthetic(void)
{
    json_t *series = json_object(), *units = json_object();
    for (int v = 0; v < LO_NX; v++) {
        /* angles 1 + 0.1 v times 0.1..0.5 rad: plausible for the readers' unit check */
        double sc = v < LO_NQ && !strcmp(lo_coord_unit(v), "rad") ? 1.0 + 0.1 * v : v + 1.0;
        json_object_set_new(series, lo_state_name(v), arr(lin, sc));
        json_object_set_new(units, lo_state_name(v),
                            json_string(v < LO_NQ ? lo_coord_unit(v) : "-"));
    }
    for (int j = 0; j < LO_NU; j++) {
        char nm[64];
        snprintf(nm, sizeof nm, "u/%s", lo_muscle_name(j));
        json_object_set_new(series, nm, arr(lin, 0.1));
        json_object_set_new(units, nm, json_string("-"));
    }
    json_object_set_new(series, "knee_r/F_acl_bw", arr(bump, 1.13));
    json_object_set_new(series, "knee_l/F_acl_bw", arr(bump2, 0.32));
    json_object_set_new(series, "snow/total_normal_bw", arr(bump, 6.92));
    json_object_set_new(series, "angle/trunk_lean_deg", arr(cst, 54.9 / 40.0));
    json_object_set_new(series, "angle/knee_flexion_r_deg", arr(cst, 1.0));
    json_object_set_new(series, "moment/knee_r_nm_per_kg", arr(cst, 1.62 / 40.0));
    json_object_set_new(series, "data/hip_flexion_r", arr(lin2, 1.0));
    json_object_set_new(units, "angle/trunk_lean_deg", json_string("deg"));
    json_object_set_new(units, "data/hip_flexion_r", json_string("rad"));
    json_t *q = json_object_get(series, "q/hip_flexion_r");
    json_object_set_new(series, "q/hip_flexion_r", arr(lin, 1.0));
    (void)q;
    json_t *t = json_array();
    for (int k = 0; k < N; k++)
        json_array_append_new(t, json_real(-0.1 + 0.03 * k));
    return json_pack("{s:s,s:s,s:s,s:o,s:o,s:o,s:{s:i,s:f}}", "format", "landopt-result/1",
                     "process", "track", "status", "optimal", "time", t, "series", series, "units",
                     units, "solver", "iterations", 42, "wall_s", 1.5);
}

static void summary_finds_peaks_rmsd_and_posture(void)
{
    json_t *r = synthetic();
    ASSERT_INT_EQ(lo_result_summarize(r, NULL), 0);
    json_t *s = json_object_get(r, "summary");
    ASSERT_TRUE(s != NULL);
    EXPECT_STR_EQ(json_string_value(json_object_get(s, "status")), "optimal");
    json_t *pk = json_object_get(s, "peak_acl_bw"), *pt = json_object_get(s, "peak_acl_time_s");
    EXPECT_NEAR(json_number_value(json_object_get(pk, "r")), 1.13 * bump(0.02), 1e-12);
    EXPECT_NEAR(json_number_value(json_object_get(pt, "r")), 0.02, 1e-12);
    EXPECT_NEAR(json_number_value(json_object_get(pt, "l")), 0.05, 1e-12);
    EXPECT_NEAR(json_number_value(json_object_get(s, "peak_grf_bw")), 6.92 * bump(0.02), 1e-12);
    /* touchdown: the first crossing of 0.1 BW, interpolated between the nodes around it */
    double td = json_number_value(json_object_get(s, "touchdown_detected_s"));
    EXPECT_RANGE(td, -0.1, 0.02);
    EXPECT_TRUE(6.92 * bump(td - 1e-3) < 0.1 + 0.05 && 6.92 * bump(td + 0.03) > 0.1);
    /* rmsd: q - data = -0.01 rad everywhere */
    EXPECT_NEAR(json_number_value(json_object_get(json_object_get(s, "rmsd_deg"), "hip_flexion_r")),
                0.01 * 180.0 / PI, 1e-9);
    /* only the tracked coordinates when the result says which */
    json_object_set_new(r, "tracked", json_pack("{s:f}", "knee_angle_r", 3.0));
    ASSERT_INT_EQ(lo_result_summarize(r, NULL), 0);
    s = json_object_get(r, "summary");
    EXPECT_INT_EQ(json_object_size(json_object_get(s, "rmsd_deg")), 0);
    json_object_del(r, "tracked");
    ASSERT_INT_EQ(lo_result_summarize(r, NULL), 0);
    s = json_object_get(r, "summary");
    json_t *at = json_object_get(s, "at_peak_acl_r");
    EXPECT_NEAR(json_number_value(json_object_get(at, "time_s")), 0.02, 1e-12);
    EXPECT_NEAR(json_number_value(json_object_get(at, "trunk_lean_deg")), 54.9, 1e-9);
    EXPECT_NEAR(json_number_value(json_object_get(json_object_get(at, "knee_flexion_deg"), "r")),
                40.0, 1e-12);
    EXPECT_NEAR(
        json_number_value(json_object_get(json_object_get(at, "moments_nm_per_kg"), "knee_r")),
        1.62, 1e-12);
    /* a/<muscle> of synthetic() is (index + 1) (0.2 + t) at t = 0.02 */
    EXPECT_NEAR(json_number_value(json_object_get(json_object_get(at, "activation"), "vasti_r")),
                (LO_X_A + LO_M_VASTI_R + 1.0) * 0.22, 1e-12);
    EXPECT_INT_EQ(json_integer_value(json_object_get(s, "iterations")), 42);
    EXPECT_NEAR(json_number_value(json_object_get(s, "solve_seconds")), 1.5, 0);
    json_decref(r);
}

static int count_char(const char *s, char c)
{
    int n = 0;
    for (; *s && *s != '\n'; s++)
        n += *s == c;
    return n;
}

/* The first node is tied to the dynamics by no collocation interval: a spike there (an
 * unconstrained fibre length's force) is not the landing's peak. `landopt study` printed its
 * peaks over nodes 1.. while the summary took node 0 too; now there is one rule (result.h). */
/* The RMSD is over time, not over the nodes: on a grid with three dense steps where the error
 * is, a node mean would count that stretch once per node. Hand values: nodes at 0, 0.1, 0.11,
 * 0.12, 0.2 s, e = 0, 0, 1, 0, 0 (a 1-unit spike at 0.11 s): integral e^2 dt by trapezoids =
 * 0.5*0.01*1 + 0.5*0.01*1 = 0.01 over 0.2 s, RMSD sqrt(0.05) = 0.2236 (the node mean: sqrt(1/5)
 * = 0.447). A node without a value leaves out its intervals; a constant error is itself. */
static void rmsd_is_over_time_not_nodes(void)
{
    json_t *t = json_pack("[f,f,f,f,f]", 0.0, 0.1, 0.11, 0.12, 0.2);
    json_t *a = json_pack("[f,f,f,f,f]", 2.0, 2.0, 3.0, 2.0, 2.0);
    json_t *b = json_pack("[f,f,f,f,f]", 2.0, 2.0, 2.0, 2.0, 2.0);
    EXPECT_NEAR(lo_result_rmsd_over_time(t, a, b), sqrt(0.05), 1e-12);
    EXPECT_NEAR(lo_result_rmsd_over_time(t, b, NULL), 2.0, 1e-12); /* of a alone */
    json_array_set_new(a, 4, json_null()); /* no value (jansson has no NaN): 0.01 over 0.12 s */
    EXPECT_NEAR(lo_result_rmsd_over_time(t, a, b), sqrt(0.01 / 0.12), 1e-12);
    json_array_append_new(b, json_real(1.0)); /* lengths differ */
    EXPECT_TRUE(isnan(lo_result_rmsd_over_time(t, a, b)));
    json_decref(t);
    json_decref(a);
    json_decref(b);
}

static void summary_peaks_leave_out_the_first_node(void)
{
    json_t *r = synthetic();
    json_t *series = json_object_get(r, "series");
    json_array_set_new(json_object_get(series, "knee_r/F_acl_bw"), 0, json_real(50.0));
    json_array_set_new(json_object_get(series, "snow/total_normal_bw"), 0, json_real(50.0));
    ASSERT_INT_EQ(lo_result_summarize(r, NULL), 0);
    json_t *s = json_object_get(r, "summary");
    double pk = json_number_value(json_object_get(json_object_get(s, "peak_acl_bw"), "r"));
    double pt = json_number_value(json_object_get(json_object_get(s, "peak_acl_time_s"), "r"));
    fprintf(stderr, "peak ACL right %.6g BW at %.3f s (node 0 holds 50 BW; bump peak %.6g at 0.02 s)\n",
            pk, pt, 1.13 * bump(0.02));
    EXPECT_NEAR(pk, 1.13 * bump(0.02), 1e-12);
    EXPECT_NEAR(pt, 0.02, 1e-12);
    EXPECT_NEAR(json_number_value(json_object_get(s, "peak_grf_bw")), 6.92 * bump(0.02), 1e-12);
    EXPECT_INT_EQ(LO_RESULT_PEAK_FROM, 1);
    EXPECT_TRUE(lo_result_status_ok("optimal") && lo_result_status_ok("acceptable"));
    EXPECT_TRUE(!lo_result_status_ok("not_converged") && !lo_result_status_ok(NULL));
    json_decref(r);
}

static void csv_has_a_column_per_series_and_a_units_line(void)
{
    json_t *r = synthetic();
    char *text;
    size_t len;
    ASSERT_INT_EQ(lo_result_emit(r, LO_FMT_CSV, &text, &len, NULL), 0);
    int nseries = (int)json_object_size(json_object_get(r, "series"));
    EXPECT_INT_EQ(count_char(text, ','), nseries); /* time + nseries columns */
    EXPECT_TRUE(!strncmp(text, "time,q/trunk_tx,q/trunk_ty,", 27));
    const char *l2 = strchr(text, '\n') + 1;
    EXPECT_TRUE(!strncmp(l2, "s,m,m,rad,", 10));
    int lines = 0;
    for (size_t k = 0; k < len; k++)
        lines += text[k] == '\n';
    EXPECT_INT_EQ(lines, N + 2);
    /* a value: row 3 (node 1) column q/trunk_ty = 2 * (0.2 - 0.07) */
    const char *row = strchr(l2, '\n') + 1;
    row = strchr(row, '\n') + 1;
    double t, a, b;
    EXPECT_INT_EQ(sscanf(row, "%lf,%lf,%lf", &t, &a, &b), 3);
    EXPECT_NEAR(t, -0.07, 1e-12);
    EXPECT_NEAR(b, 2 * 0.13, 1e-9);
    free(text);
    json_decref(r);
}

/* The value in row `row` (0-based, after the labels) of the column labelled `label`. */
static double sto_cell(const char *text, const char *label, int row)
{
    const char *labels = strstr(text, "endheader\n");
    if (!labels) return NAN;
    labels += 10;
    int col = -1, j = 0;
    size_t ll = strlen(label);
    for (const char *p = labels; p && *p != '\n'; j++) {
        if (!strncmp(p, label, ll) && (p[ll] == '\t' || p[ll] == '\n')) col = j;
        p = strpbrk(p, "\t\n");
        if (p && *p == '\t') p++;
    }
    if (col < 0) return NAN;
    const char *r = strchr(labels, '\n') + 1;
    for (int k = 0; k < row; k++)
        r = strchr(r, '\n') + 1;
    for (int c = 0; c < col; c++)
        r = strchr(r, '\t') + 1;
    return strtod(r, NULL);
}

static void sto_header_is_what_opensim_reads(void)
{
    json_t *r = synthetic();
    char *text;
    size_t len;
    ASSERT_INT_EQ(lo_result_emit(r, LO_FMT_STO, &text, &len, NULL), 0);
    /* 25 coordinates x (value, speed) + 16 activations; no fibre lengths without Lceopt */
    char head[256];
    snprintf(head, sizeof head,
             "landopt track solve states\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=no\n", N,
             1 + 2 * LO_NQ + LO_NMUS);
    EXPECT_TRUE(!strncmp(text, head, strlen(head)));
    EXPECT_TRUE(strstr(text, "\nomitted_fiber_length=") != NULL);
    const char *labels = strstr(text, "endheader\n") + 10;
    EXPECT_TRUE(!strncmp(labels,
                         "time\t/jointset/ground_trunk/trunk_tx/value\t"
                         "/jointset/ground_trunk/trunk_tx/speed\t",
                         80));
    EXPECT_INT_EQ(count_char(labels, '\t'), 2 * LO_NQ + LO_NMUS);
    /* knee: q/knee_angle_r = 1.4 (0.2 + t) rad at node 1 (t = -0.07) */
    EXPECT_NEAR(sto_cell(text, "/jointset/knee_r/knee_angle_r/value", 1), 1.4 * 0.13, 1e-9);
    free(text);
    /* with Lceopt the fibre length is in m */
    json_t *lo = json_object();
    for (int j = 0; j < LO_NMUS; j++)
        json_object_set_new(lo, lo_muscle_name(j), json_real(0.1));
    json_object_set_new(r, "muscle_lceopt_m", lo);
    ASSERT_INT_EQ(lo_result_emit(r, LO_FMT_STO, &text, &len, NULL), 0);
    EXPECT_TRUE(strstr(text, "omitted_fiber_length") == NULL);
    EXPECT_NEAR(sto_cell(text, "/forceset/vasti_r/fiber_length", 1),
                0.1 * (LO_X_LCE + LO_M_VASTI_R + 1.0) * 0.13, 1e-9);
    free(text);
    /* the motion file holds degrees and says so; positions stay in m */
    ASSERT_INT_EQ(lo_result_emit(r, LO_FMT_MOT, &text, &len, NULL), 0);
    EXPECT_TRUE(strstr(text, "\ninDegrees=yes\n") != NULL);
    EXPECT_NEAR(sto_cell(text, "knee_angle_r", 1), 1.4 * 0.13 * 180.0 / PI, 1e-7);
    EXPECT_NEAR(sto_cell(text, "trunk_tx", 1), 0.13, 1e-12);
    free(text);
    /* derived series keep their names with units; the trunk lean stays in degrees */
    ASSERT_INT_EQ(lo_result_emit(r, LO_FMT_DERIVED, &text, &len, NULL), 0);
    EXPECT_NEAR(sto_cell(text, "angle/trunk_lean_deg", 0), 54.9, 1e-8);
    EXPECT_NEAR(sto_cell(text, "data/hip_flexion_r_rad", 0), 0.2 - 0.1 + 0.01, 1e-12);
    free(text);
    json_decref(r);
}

static void stages_get_prefixed_columns_and_bad_documents_are_refused(void)
{
    json_t *a = synthetic(), *b = synthetic();
    json_object_set_new(a, "name", json_string("baseline"));
    json_object_set_new(b, "name", json_string("minimize_acl"));
    json_t *doc = json_pack("{s:s,s:[o,o]}", "process", "study", "stages", a, b);
    char *text;
    size_t len;
    ASSERT_INT_EQ(lo_result_emit(doc, LO_FMT_CSV, &text, &len, NULL), 0);
    int nseries = (int)json_object_size(json_object_get(a, "series"));
    EXPECT_INT_EQ(count_char(text, ','), 2 * nseries);
    EXPECT_TRUE(strstr(text, ",baseline:q/trunk_tx,") && strstr(text, ",minimize_acl:q/trunk_tx,"));
    free(text);
    json_decref(doc);
    lo_error err;
    json_t *bad = synthetic();
    json_array_remove(json_object_get(json_object_get(bad, "series"), "q/knee_angle_r"), 0);
    EXPECT_INT_EQ(lo_result_emit(bad, LO_FMT_STO, &text, &len, &err), LO_EINVAL);
    EXPECT_STR_EQ(err.pointer, "/series/q/knee_angle_r");
    EXPECT_INT_EQ(lo_result_emit(bad, LO_FMT_CSV, &text, &len, &err), LO_EINVAL);
    EXPECT_STR_EQ(err.pointer, "/series/q/knee_angle_r");
    json_object_del(bad, "time");
    EXPECT_INT_EQ(lo_result_emit(bad, LO_FMT_CSV, &text, &len, &err), LO_EINVAL);
    json_decref(bad);
    EXPECT_INT_EQ(lo_result_format_parse("sto"), LO_FMT_STO);
    EXPECT_INT_EQ(lo_result_format_parse("states"), LO_FMT_STO);
    EXPECT_INT_EQ(lo_result_format_parse("controls"), LO_FMT_CONTROLS);
    EXPECT_INT_EQ(lo_result_format_parse("mot"), LO_FMT_MOT);
    EXPECT_INT_EQ(lo_result_format_parse("derived"), LO_FMT_DERIVED);
    EXPECT_INT_EQ(lo_result_format_parse("xlsx"), -1);
}

static void trajectory_reads_back_and_interpolates(void)
{
    json_t *r = synthetic();
    lo_result_traj tr;
    lo_error err;
    ASSERT_INT_EQ(lo_result_read_trajectory(r, "/w", &tr, &err), 0);
    EXPECT_INT_EQ(tr.n, N);
    double x[LO_NX], u[LO_NU];
    lo_result_traj_eval(&tr, -0.085, x, u); /* halfway between nodes 0 and 1 */
    EXPECT_NEAR(x[LO_X_A + 3], (LO_X_A + 4.0) * (0.2 - 0.085), 1e-12);
    EXPECT_NEAR(u[5], 0.1 * (0.2 - 0.085), 1e-12);
    lo_result_traj_eval(&tr, 5.0, x, u); /* held at the end */
    EXPECT_NEAR(x[0], 0.2 + 0.2, 1e-12);
    EXPECT_TRUE(tr.lambda == NULL && tr.zl == NULL); /* no "multipliers": none, not an error */
    lo_result_traj_cleanup(&tr);
    /* multipliers are read when consistent with the trajectory (nvar = n (nx + nu)), and
     * ignored, never an error, when not: a short array, a wrong nvar */
    int nvar = N * (LO_NX + LO_NU), ncon = (N - 1) * 82;
    json_t *zl = json_array(), *zu = json_array(), *lam = json_array();
    for (int k = 0; k < nvar; k++) {
        json_array_append_new(zl, json_real(0.5 * k));
        json_array_append_new(zu, json_real(0.25));
    }
    for (int k = 0; k < ncon; k++)
        json_array_append_new(lam, json_real(-1.0 * k));
    json_object_set_new(r, "multipliers",
                        json_pack("{s:s,s:s,s:i,s:i,s:o,s:o,s:o}", "rows", "physical",
                                  "scheme", "backward_euler", "nvar", nvar, "ncon", ncon,
                                  "lambda", lam, "z_L", zl, "z_U", zu));
    ASSERT_INT_EQ(lo_result_read_trajectory(r, "/w", &tr, &err), 0);
    ASSERT_TRUE(tr.lambda != NULL && tr.zl != NULL && tr.zu != NULL);
    EXPECT_INT_EQ(tr.nvar, nvar);
    EXPECT_INT_EQ(tr.ncon, ncon);
    EXPECT_STR_EQ(tr.rows, "physical");
    EXPECT_STR_EQ(tr.scheme, "backward_euler");
    EXPECT_NEAR(tr.zl[7], 3.5, 0);
    EXPECT_NEAR(tr.lambda[ncon - 1], -(ncon - 1.0), 0);
    lo_result_traj_cleanup(&tr);
    json_array_remove(json_object_get(json_object_get(r, "multipliers"), "z_U"), 0);
    ASSERT_INT_EQ(lo_result_read_trajectory(r, "/w", &tr, &err), 0);
    EXPECT_TRUE(tr.lambda == NULL && tr.zl == NULL && tr.zu == NULL); /* a short z_U */
    lo_result_traj_cleanup(&tr);
    json_object_set_new(json_object_get(r, "multipliers"), "nvar", json_integer(nvar + 1));
    ASSERT_INT_EQ(lo_result_read_trajectory(r, "/w", &tr, &err), 0);
    EXPECT_TRUE(tr.lambda == NULL); /* nvar not the trajectory's */
    lo_result_traj_cleanup(&tr);
    json_object_del(json_object_get(r, "series"), "lce/vasti_l");
    EXPECT_INT_EQ(lo_result_read_trajectory(r, "/w", &tr, &err), LO_EINVAL);
    EXPECT_STR_EQ(err.pointer, "/w/series/lce/vasti_l");
    json_decref(r);
}

/* A result written as CSV or as OpenSim states is tracking data: its coordinates come back
 * (q/<coord> and /jointset/<joint>/<coord>/value), the rest is ignored. */
static void written_results_read_back_as_tracking_data(void)
{
    json_t *r = synthetic();
    for (int f = LO_FMT_CSV; f <= LO_FMT_STO; f++) {
        char *text;
        size_t len;
        ASSERT_INT_EQ(lo_result_emit(r, f, &text, &len, NULL), 0);
        lo_tracking *tr = NULL;
        lo_error err;
        int rc = f == LO_FMT_CSV ? lo_tracking_parse_csv(text, len, 1, "/c", 100, &tr, &err)
                                 : lo_tracking_parse_mot(text, len, "/c", 100, &tr, &err);
        if (rc) fprintf(stderr, "%s\n", err.text);
        free(text);
        ASSERT_INT_EQ(rc, 0);
        EXPECT_INT_EQ(tr->n, N);
        for (int i = 0; i < LO_NQ; i++) {
            ASSERT_TRUE(tr->v[i] != NULL);
            double scale = i == LO_Q_HIP_R                    ? 1.0 /* synthetic() overrides it */
                           : !strcmp(lo_coord_unit(i), "rad") ? 1.0 + 0.1 * i
                                                              : i + 1.0;
            for (int k = 0; k < N; k++)
                EXPECT_NEAR(tr->v[i][k], scale * lin(-0.1 + 0.03 * k), 1e-9);
        }
        lo_tracking_destroy(tr);
    }
    json_decref(r);
}

/* The JSON writer keeps every double: a result read back is the result written, so a warm start
 * from a file starts where the solve ended (with 12 digits the study's ACL stage from the
 * baseline's file took 115 iterations against 98 in-process; round 6, README). */
static void json_numbers_read_back_exactly(void)
{
    json_t *r = synthetic();
    const double awkward[] = {0.1 + 0.2, 1.0 / 3.0, -2.718281828459045e-7, 6.02214076e23,
                              4.9406564584124654e-324, 0.30000000000000004};
    json_t *a = json_array();
    for (size_t k = 0; k < sizeof awkward / sizeof awkward[0]; k++)
        json_array_append_new(a, json_real(awkward[k]));
    json_object_set_new(r, "awkward", a);
    char *text;
    size_t len;
    ASSERT_INT_EQ(lo_result_emit(r, LO_FMT_JSON, &text, &len, NULL), 0);
    json_t *back = json_loadb(text, len, 0, NULL);
    free(text);
    ASSERT_TRUE(back != NULL);
    const json_t *b = json_object_get(back, "awkward");
    for (size_t k = 0; k < sizeof awkward / sizeof awkward[0]; k++) {
        double v = json_real_value(json_array_get(b, k));
        if (v != awkward[k]) fprintf(stderr, "  written %.17g, read %.17g\n", awkward[k], v);
        EXPECT_TRUE(v == awkward[k]);
    }
    const json_t *t0 = json_array_get(json_object_get(r, "time"), 3);
    const json_t *t1 = json_array_get(json_object_get(back, "time"), 3);
    EXPECT_TRUE(json_real_value(t0) == json_real_value(t1)); /* -0.1 + 0.03 * 3 */
    json_decref(back);
    json_decref(r);
}

int main(void)
{
    TEST_RUN(summary_finds_peaks_rmsd_and_posture);
    TEST_RUN(rmsd_is_over_time_not_nodes);
    TEST_RUN(summary_peaks_leave_out_the_first_node);
    TEST_RUN(csv_has_a_column_per_series_and_a_units_line);
    TEST_RUN(sto_header_is_what_opensim_reads);
    TEST_RUN(stages_get_prefixed_columns_and_bad_documents_are_refused);
    TEST_RUN(trajectory_reads_back_and_interpolates);
    TEST_RUN(written_results_read_back_as_tracking_data);
    TEST_RUN(json_numbers_read_back_exactly);
    return TEST_DONE();
}
