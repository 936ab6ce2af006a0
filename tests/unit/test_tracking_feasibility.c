/*
 * test_tracking_feasibility.c: the check of what tracking data ask of the model (api/feasibility.h).
 *
 * Oracles (hand geometry, not the model's kinematics code): with every joint at 0 and the trunk
 * upright the leg hangs straight and the flat ski's base lies L_thigh + L_shank + |ski.base_y|
 * below the hip (gait2d's segment lengths scaled by body height / 1.80 m); a hip falling at a
 * constant 1.1 m/s therefore touches at a time, speed and final penetration computed here by
 * hand; a hip that decelerates at 20 m/s^2 one metre above the snow brakes with nothing to brake
 * against (20 + g cos(slope) of unexplained deceleration). The bundled reference landing, made by
 * the model itself, must pass with the right ski first.
 */
#include <jansson.h>
#include <math.h>

#include "feasibility.h"
#include "lo_test.h"
#include "model.h"
#include "tracking.h"

/* posture held constant, trunk_ty(t) = a + b t + c t^2 on [0, 0.2] s, 201 samples */
static lo_tracking *make_tracking(double a, double b, double c)
{
    json_t *time = json_array(), *sig = json_object();
    const char *names[9] = {"trunk_tx",      "trunk_ty",     "trunk_tilt",
                            "hip_flexion_r", "knee_angle_r", "ankle_angle_r",
                            "hip_flexion_l", "knee_angle_l", "ankle_angle_l"};
    for (int k = 0; k < 9; k++)
        json_object_set_new(sig, names[k], json_array());
    for (int i = 0; i <= 200; i++) {
        double t = 1e-3 * i;
        json_array_append_new(time, json_real(t));
        for (int k = 0; k < 9; k++) {
            double v = k == 1 ? a + b * t + c * t * t : k == 0 ? 20.0 * t : 0.0;
            json_array_append_new(json_object_get(sig, names[k]), json_real(v));
        }
    }
    json_t *doc = json_pack("{s:o,s:o,s:s}", "time", time, "signals", sig, "angle_unit", "deg");
    lo_tracking *tr = NULL;
    lo_error err;
    int rc = lo_tracking_from_json(doc, "/t", 10000, 1 << 20, &tr, &err);
    if (rc) fprintf(stderr, "tracking: %s\n", err.text);
    json_decref(doc);
    return tr;
}

static double straight_leg_reach(const lo_model_params *p)
{
    double s = p->body_height / 1.80; /* gait2d's length scaling */
    return s * (p->segref[LO_SEG_THIGH].length + p->segref[LO_SEG_SHANK].length) - p->ski.base_y;
}

static void falling_straight_leg_penetrates(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    p.slope = 0.0; /* upright trunk and straight legs put the ski flat on level snow */
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&p, &m, NULL), 0);
    double reach = straight_leg_reach(&p), g = 9.81, b = -1.1, c = -0.5 * g;
    lo_tracking *tr = make_tracking(1.2, b, c); /* ballistic: no unexplained deceleration */
    ASSERT_TRUE(tr != NULL);
    lo_feasibility f;
    lo_error err;
    ASSERT_INT_EQ(lo_feasibility_check(m, tr, 0.0, 0.2, NULL, &f, &err), 0);
    /* lowest point within contact_tol = 2 mm: 1.2 + b t + c t^2 = reach + 2e-3 */
    double cc = 1.2 - reach - 2e-3, t_touch = (-b - sqrt(b * b - 4 * c * cc)) / (2 * c);
    fprintf(stderr, "reach %.4f m: contact at %.4f s (hand %.4f), speed %.3f m/s, "
                    "penetration %.1f mm at %.3f s\n",
            reach, f.contact_t[0], t_touch, f.contact_speed[0], 1e3 * f.max_penetration,
            f.max_penetration_t);
    EXPECT_NEAR(f.contact_t[0], t_touch, 1.01e-3); /* the 1 ms scan */
    EXPECT_NEAR(f.contact_t[1], t_touch, 1.01e-3);
    /* the speed is a 1 ms backward difference taken at the first scan step inside 2 mm */
    EXPECT_NEAR(f.contact_speed[0], -(b + 2 * c * t_touch), 0.02);
    EXPECT_NEAR(f.max_penetration, reach - (1.2 + b * 0.2 + c * 0.04), 1e-9); /* 250 mm */
    EXPECT_NEAR(f.max_penetration_t, 0.2, 1e-12);
    EXPECT_INT_EQ(f.ok, 0);
    EXPECT_TRUE(strstr(f.message, "into the snow") != NULL);
    EXPECT_TRUE(strstr(f.message, "t = 0.200 s") != NULL);
    lo_tracking_destroy(tr);

    /* the same fall stopped 10 mm short of the penetration tolerance: ok */
    tr = make_tracking(reach - 0.01 - b * 0.2 - c * 0.04, b, c); /* ends 10 mm deep */
    ASSERT_INT_EQ(lo_feasibility_check(m, tr, 0.0, 0.2, NULL, &f, &err), 0);
    EXPECT_NEAR(f.max_penetration, 0.01, 1e-9);
    EXPECT_INT_EQ(f.ok, 1);
    EXPECT_STR_EQ(f.message, "");
    lo_tracking_destroy(tr);
    lo_model_destroy(m);
}

static void braking_in_the_air_is_reported(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&p, &m, NULL), 0);
    /* hip 2.5 m up, y'' = +20 m/s^2 (c = 10): far above the snow, braked anyway (checked more
     * than 10 ms inside the data, where the spline reproduces a parabola's acceleration) */
    lo_tracking *tr = make_tracking(2.5, -2.0, 10.0);
    ASSERT_TRUE(tr != NULL);
    lo_feasibility f;
    lo_error err;
    ASSERT_INT_EQ(lo_feasibility_check(m, tr, 0.0, 0.2, NULL, &f, &err), 0);
    double expect = 20.0 + 9.81 * cos(p.slope);
    fprintf(stderr, "floating brake %.3f m/s^2 (hand %.3f), clearance %.3f m\n",
            f.max_float_brake, expect, f.max_float_clearance);
    EXPECT_NEAR(f.max_float_brake, expect, 0.05); /* cubic spline of a parabola: near exact */
    EXPECT_TRUE(f.max_float_clearance > 0.5);
    EXPECT_TRUE(isnan(f.contact_t[0]) && isnan(f.contact_t[1]));
    EXPECT_INT_EQ(f.ok, 0);
    EXPECT_TRUE(strstr(f.message, "higher than the legs reach") != NULL);
    lo_tracking_destroy(tr);
    /* free fall normal to the slope (y'' = -g cos slope): nothing unexplained */
    tr = make_tracking(2.5, -2.0, -0.5 * 9.81 * cos(p.slope));
    ASSERT_INT_EQ(lo_feasibility_check(m, tr, 0.0, 0.2, NULL, &f, &err), 0);
    fprintf(stderr, "free fall: brake %.3f at %.4f s\n", f.max_float_brake, f.max_float_brake_t);
    EXPECT_NEAR(f.max_float_brake, 0.0, 0.05);
    EXPECT_INT_EQ(f.ok, 1);
    lo_tracking_destroy(tr);
    lo_model_destroy(m);
}

static void reference_landing_is_feasible(void)
{
    lo_model_params p;
    lo_model_params_default(&p);
    lo_model *m = NULL;
    ASSERT_INT_EQ(lo_model_create(&p, &m, NULL), 0);
    json_t *ref = json_pack("{s:s}", "reference", "reference_landing");
    lo_tracking *tr = NULL;
    lo_error err;
    ASSERT_INT_EQ(lo_tracking_from_json(ref, "/t", 10000, 1 << 20, &tr, &err), 0);
    json_decref(ref);
    lo_feasibility f;
    ASSERT_INT_EQ(lo_feasibility_check(m, tr, -0.1, 0.27, NULL, &f, &err), 0);
    fprintf(stderr,
            "reference: ok %d; contact right %.3f s at %.2f m/s, left %.3f s at %.2f m/s; "
            "penetration %.1f mm; floating brake %.2f m/s^2 %s\n",
            f.ok, f.contact_t[0], f.contact_speed[0], f.contact_t[1], f.contact_speed[1],
            1e3 * f.max_penetration, f.max_float_brake, f.message);
    EXPECT_INT_EQ(f.ok, 1);
    EXPECT_TRUE(f.contact_t[0] < f.contact_t[1]);   /* right ski first (paper, section 3.1) */
    /* the model's own landing drags the right tail from about 20 ms before the template's
     * touchdown (data/README.md): its straight-ski lowest point touches then, pitching down
     * onto the snow faster than the body's ~5 m/s (a 1.29 m landing) */
    EXPECT_RANGE(f.contact_t[0], -0.025, 0.005);
    EXPECT_RANGE(f.contact_speed[0], 3.0, 8.0);
    lo_feasibility_tol tol;
    lo_feasibility_defaults(m, &tol);
    fprintf(stderr, "penetration limit %.1f mm (15 BW on one flat ski at %.0f N/m per segment)\n",
            1e3 * tol.penetration_tol, p.snow.stiffness);
    EXPECT_NEAR(tol.penetration_tol, 15 * 779.0 / (9 * p.snow.stiffness), 1e-9);
    EXPECT_TRUE(f.max_penetration < tol.penetration_tol);
    EXPECT_TRUE(f.max_penetration > 0.01);          /* the model's landing does sink in */
    lo_tracking_destroy(tr);
    lo_model_destroy(m);
}

int main(void)
{
    TEST_RUN(falling_straight_leg_penetrates);
    TEST_RUN(braking_in_the_air_is_reported);
    TEST_RUN(reference_landing_is_feasible);
    return TEST_DONE();
}
