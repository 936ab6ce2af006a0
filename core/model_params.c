/*
 * model_params.c: the default skier and the one parameter table.
 *
 * The table below lists every number of lo_model_params (except the knee data, which the knee
 * model owns: knee.c, api/knee_json.c) once, as an lo_option row (lo_option.h): its JSON name,
 * its default, unit, allowed range, provenance, an estimate flag and a sentence of documentation.
 * The JSON loader, the range checks and `landopt model describe` all walk it, so a parameter added
 * here is loadable, checked and documented at once. Entries marked per-muscle expand to one entry
 * per muscle, named "muscles.<lo_muscle_name(j)>.<field>".
 *
 * Provenance tags as in docs/PARAMETERS.md section 0: [V] checked against a source, [V-H]
 * Heinrich et al. 2020, [D] derived, [E] engineering estimate (is_estimate = 1). Every value's
 * primary source and derivation: docs/PARAMETERS.md, the section each provenance string names.
 *
 * Defaults, and why:
 * - Segments: gait2d's Winter (2005) values for 75 kg, 1.80 m as in the gait2dc parameter file
 *   (docs/PARAMETERS.md section 3), scaled by mass and height with gait2d's rules.
 * - Body mass 79.4 kg [D]: Heinrich 2020 reports the baseline peak ACL force as 1.13 BW = 880 N,
 *   so BW = 779 N and m = 779/9.81. BW (for reporting) is body mass x g, equipment excluded.
 *   Height 1.80 m [E] (gait2d's reference; the paper does not give it).
 * - Equipment per foot [E]: race boot 2.2 kg, binding + race plate 2.2 kg; skis 2.11 m [V-H] of
 *   9 segments, masses and joint springs from a laminate estimate (docs/PARAMETERS.md section 5)
 *   3.2, damping c_i = 2 ms x k_i; ski base 0.15 m below the ankle (gait2d ankle height 0.07 m,
 *   boot sole ~0.03 m, stand height ~0.05 m), ski midpoint 0.06 m ahead of the ankle (the boot
 *   centre mark over the ski's centre).
 * - Joint limits: gait2d MAN table 2.1 (K 5000 N m/rad, phi0 2 deg, B 0.1 N m s/rad; hip -30..160
 *   deg, knee -160..5 deg). No ankle limit: the boot restrains the ankle.
 * - Boot [E] (3.4): forward 7 N m/deg beyond a neutral lean of 15 deg, unloading at 60 %, rear
 *   35 N m/deg after 3 deg of free play, blend speed 0.5 rad/s (0.1 rad/s switched 40 % of
 *   the moment within +-0.1 rad/s; landing ankle speeds are 1-5 rad/s), smoothing 1 deg.
 * - Snow contact [E] (snow.h): 7e3 N/m per segment, the lumped series compliance of heel pad,
 *   liner, boot sole, binding and plate, ski flattening, shank soft tissue and compacting snow
 *   (the snow alone would be 1.5e6-1.5e7 N/m per segment), calibrated on the model's own landing
 *   to the paper's peak snow force (6.92 BW): of 1e4 / 7e3 / 5e3 the value whose right ski's
 *   own peak is nearest (8.2-8.5 / 7.0 / 6.0 BW; data/README.md "Calibration").
 *   Hunt-Crossley 1.5 s/m [E] (well damped lumped tissue and snow), saturating at 0.5 m/s
 *   (rate factor 0.25..1.75; unsaturated, 0.75 s/m multiplied the force by 4.75 at 5 m/s and
 *   pulled points leaving faster than 1.33 m/s), smoothing y0 = 2 mm, gait2d's ContactY0 (the
 *   attraction in the air, k y0^2/(4y), is ~0.03 N per point at 0.3 m; the standing skier
 *   floats ~0.2 mm above where a sharp contact would put it),
 *   mu 0.05, friction speed scale 0.1 m/s (skis slide at 20-30 m/s, so tanh(vx/v0) is 1).
 * - Slope 26 deg [E/D]: the paper's trunk lean of 54.9 deg to the vertical against a trunk about
 *   28 deg ahead of the slope normal implies a 25-30 deg landing slope (reference 4).
 * - Muscles: Gerritsen et al. 1996 via gait2d (table 3.1) [V]; shared constants of the implicit
 *   gait2d as in its parameter file (table 3.2, column VM: umax 0.05, Vmax 10 Lceopt/s, Tact
 *   0.05 s, Tdeact 0.06 s, Arel 0.25, gmax 1.5, damping 0.001), because Heinrich's model is the
 *   implicit gait2d formulation (van den Bogert et al. 2011); linear SEE/PEE terms 0.01 Fmax/m
 *   as in the G2D code.
 */
#include "model_params.h"
#include "lo_hash.h"
#include "model_names.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#define DEG (M_PI / 180.0)

/* ---- the table: every default in its row ---------------------------------------------- */

/* The rows are lo_option (lo_option.h): a scalar (PD), a fixed-length array (PA) or a per-muscle
 * field (PM, expanded to muscles.<name>.<field> for each of the 16 muscles), each with its
 * default, range, unit, provenance (the row's source), the estimate flag and its sentence. A
 * per-muscle default is a block per muscle of one side, in the order iliopsoas, glutei,
 * hamstrings, rectus femoris, vasti, gastrocnemius, soleus, tibialis anterior (Gerritsen et al.
 * 1996 as tabulated in gait2d, docs/PARAMETERS.md section 9; the left side is identical). */
#define V(...) ((const double[]){__VA_ARGS__})
#define EST(e) ((e) ? LO_OPT_ESTIMATE : 0)
#define PD(nm, off, d, mn, mx, u, prov, est, text)                                                 \
    {                                                                                              \
        .name = nm, .type = LO_OPT_DOUBLE, .offset = off, .def = d, .min = mn, .max = mx,          \
        .unit = u, .source = prov, .flags = EST(est), .doc = text                                  \
    }
#define PA(nm, n, off, dv, mn, mx, u, prov, est, text)                                             \
    {                                                                                              \
        .name = nm, .type = LO_OPT_ARRAY, .size = n, .offset = off, .def_v = dv, .min = mn,        \
        .max = mx, .unit = u, .source = prov, .flags = EST(est), .doc = text                       \
    }
#define PM(nm, n, off, dv, mn, mx, u, prov, est, text)                                             \
    {                                                                                              \
        .name = nm, .type = (n) > 1 ? LO_OPT_ARRAY : LO_OPT_DOUBLE, .size = (n) > 1 ? (n) : 0,     \
        .offset = off, .def_v = dv, .min = mn, .max = mx, .unit = u, .source = prov,               \
        .flags = LO_OPT_PER_MUSCLE | EST(est), .doc = text                                         \
    }

#define OFF(f)  offsetof(lo_model_params, f)
#define MOFF(f) offsetof(lo_muscle_params, f)
#define G2DC                                                                                       \
    "Winter 2005 (75 kg, 1.80 m) via the gait2dc parameter file, docs/PARAMETERS.md section 3"
#define MAN21   "gait2d manual (van den Bogert 2010), joint range table, docs/PARAMETERS.md section 7"
#define GERR    "Gerritsen et al. 1996 as tabulated in gait2d, docs/PARAMETERS.md section 9"
#define VM32    "implicit gait2d parameter file, muscle section, docs/PARAMETERS.md section 10"
#define G2DCODE "gait2d code (gait2d.c), docs/PARAMETERS.md section 10"
#define SKI32   "[E] laminate estimate, docs/PARAMETERS.md section 5"
#define SNOW33  "[E] docs/PARAMETERS.md section 6"
#define BOOT34  "[E] shape after Eberle et al. 2017, docs/PARAMETERS.md section 8"

#define SEG(key, idx, label, dm, dinertia, dcm, dlen)                                              \
    PD("segments." key ".mass", OFF(segref[idx].mass), dm, 0.1, 200, "kg", G2DC, 0,                \
       label " mass for the 75 kg reference (scaled by body.mass/75)"),                            \
        PD("segments." key ".inertia", OFF(segref[idx].inertia), dinertia, 1e-5, 50, "kg m^2",     \
           G2DC, 0,                                                                                \
           label " moment of inertia about the CM for 75 kg, 1.80 m (scaled by "                   \
                 "(M/75)(H/1.8)^2)"),                                                              \
        PA("segments." key ".cm", 2, OFF(segref[idx].cm), dcm, -1.5, 1.5, "m", G2DC, 0,            \
           label " centre of mass (x, y) in the segment frame for 1.80 m (scaled by H/1.8)"),      \
        PD("segments." key ".length", OFF(segref[idx].length), dlen, 0.01, 2.0, "m", G2DC, 0,      \
           label " length for 1.80 m (scaled by H/1.8)")

#define LIMIT(key, f, label, dmin, dmax, dk, dphi0, db)                                            \
    PD("limits." key ".min", OFF(f.min), dmin, -M_PI, M_PI, "rad", MAN21, 0,                       \
       label ": lower end of the free range (gait2d: hip -30 deg, knee -160 deg)"),                \
        PD("limits." key ".max", OFF(f.max), dmax, -M_PI, M_PI, "rad", MAN21, 0,                   \
           label ": upper end of the free range (gait2d: hip 160 deg, knee 5 deg)"),               \
        PD("limits." key ".k", OFF(f.k), dk, 0, 1e6, "N m/rad", MAN21, 0,                          \
           label ": stiffness beyond the range"),                                                  \
        PD("limits." key ".phi0", OFF(f.phi0), dphi0, 1e-4, 0.5, "rad", MAN21, 0,                  \
           label ": soft-plus smoothing width (gait2d: 2 deg)"),                                   \
        PD("limits." key ".b", OFF(f.b), db, 0, 100, "N m s/rad", MAN21, 0,                        \
           label ": viscous damping")

static const lo_option defs[] = {
    PD("body.mass", OFF(body_mass), 779.0 / 9.81, 20, 200, "kg",
       "[D] Heinrich et al. 2020: 880 N = 1.13 BW, docs/PARAMETERS.md section 2", 0,
       "body mass without equipment; BW for reporting = body.mass * environment.gravity"),
    PD("body.height", OFF(body_height), 1.80, 1.0, 2.5, "m",
       "[E] gait2d reference height, docs/PARAMETERS.md section 2", 1,
       "body height (scales segment lengths)"),
    /* Winter 2005 via gait2dc_par.xls (docs/PARAMETERS.md section 3) */
    SEG("trunk", LO_SEG_TRUNK, "trunk (head, arms, torso)", 50.85, 3.177718213017602,
        V(0, 0.315504), 0.504),
    SEG("thigh", LO_SEG_THIGH, "thigh", 7.5, 0.1521750618675001, V(0, -0.190953), 0.441),
    SEG("shank", LO_SEG_SHANK, "shank", 3.4875, 0.062365344632567994, V(0, -0.1917324), 0.4428),
    SEG("foot", LO_SEG_FOOT, "foot (without boot)", 1.0875, 0.01836744174, V(0.0768, -0.0351),
        0.2736),
    PD("boot.mass", OFF(boot.mass), 2.2, 0, 10, "kg", "[E] docs/PARAMETERS.md section 4", 1,
       "ski boot mass on each foot (part of the foot body)"),
    PA("boot.cm", 2, OFF(boot.cm), V(0.04, -0.02), -0.5, 0.5, "m", "[E]", 1,
       "boot centre of mass in the foot frame (origin ankle, x forward, y up)"),
    PD("boot.inertia", OFF(boot.inertia), 0.03, 0, 1, "kg m^2", "[E]", 1,
       "boot moment of inertia about its CM"),
    PD("binding.mass", OFF(binding.mass), 2.2, 0, 10, "kg", "[E] docs/PARAMETERS.md section 4", 1,
       "binding + race plate mass on each foot (part of the foot body)"),
    PA("binding.cm", 2, OFF(binding.cm), V(0.06, -0.12), -0.5, 0.5, "m", "[E]", 1,
       "binding + plate centre of mass in the foot frame"),
    PD("binding.inertia", OFF(binding.inertia), 0.066, 0, 1, "kg m^2", "[E] 2.2 kg x 0.6 m rod", 1,
       "binding + plate moment of inertia about its CM"),
    PD("ski.length", OFF(ski.length), 2.11, 1.0, 2.5, "m", "[V-H] Heinrich 2020", 0,
       "nominal ski length; 9 rigid segments of length/9"),
    PA("ski.segment_mass", LO_PARAM_NSKISEG, OFF(ski.seg_mass),
       V(0.25, 0.29, 0.32, 0.33, 0.33, 0.33, 0.32, 0.28, 0.26), 0.01, 3, "kg", SKI32, 1,
       "mass of each ski segment, tail to tip (index 4 is fixed under the boot)"),
    PA("ski.joint_stiffness", LO_PARAM_NSKIJOINT, OFF(ski.joint_k),
       V(803, 1926, 3097, 2951, 3313, 2423, 1202, 382), 1, 1e6, "N m/rad", SKI32, 1,
       "bending spring k_i = EI(s_i)/segment length of each ski joint, tail to tip"),
    PD("ski.damping_time", OFF(ski.damping_time), 0.002, 0, 0.1, "s", SKI32, 1,
       "stiffness-proportional joint damping c_i = damping_time * k_i"),
    PD("ski.base_y", OFF(ski.base_y), -0.15, -0.4, -0.02, "m",
       "[E] ankle height + boot sole + stand", 1,
       "ski base line in the foot frame (the ankle is this far above the running surface)"),
    PD("ski.center_x", OFF(ski.center_x), 0.06, -0.3, 0.3, "m", "[E] boot centre over ski centre",
       1, "ski midpoint (centre of the middle segment) along the foot frame x"),
    PD("ski.cm_y", OFF(ski.cm_y), 0.008, 0, 0.05, "m", "[E] half the ski thickness", 1,
       "ski segment centre of mass above the base line"),
    PD("snow.stiffness", OFF(snow.stiffness), 7e3, 1e3, 1e9, "N/m",
       "[E] calibrated: lumped series compliance (snow + ski + plate/binding + boot sole/liner + "
       "heel pad + shank soft tissue) chosen on the model's own landing against the paper's peak "
       "snow force (6.92 BW at 33 ms): of 1e4 / 7e3 / 5e3, the value whose first ski's peak is "
       "nearest (8.2-8.5 / 7.0 / 6.0 BW); the snow alone would be 1.5e6-1.5e7 (Moessner et al. "
       "hardness); docs/PARAMETERS.md, data/README.md",
       1,
       "normal contact stiffness per ski segment (default 7e3: ~6 mm standing, ~85 mm under one "
       "ski's 7 BW peak)"),
    PD("snow.damping", OFF(snow.damping), 1.5, 0, 10, "s/m",
       "[E] 1.5 s/m for the well-damped lumped contact, docs/PARAMETERS.md section 6 "
       "(snow.h)",
       1,
       "Hunt-Crossley damping c: Fy = k d (1 + c vs tanh(-vy/vs)), i.e. k d (1 - c vy) when slow"),
    PD("snow.damping_speed", OFF(snow.damping_speed), 0.5, 1e-3, 100, "m/s",
       "[E] saturation of the Hunt-Crossley rate factor at 1 +- c vs (0.25..1.75 by default) "
       "instead of 4.75 at a 5 m/s impact (no pull when leaving); see snow.h",
       1,
       "speed vs at which the damping saturates; damping x damping_speed must stay below 1 (a "
       "point leaving the snow is never pulled)"),
    PD("snow.y0", OFF(snow.y0), 2e-3, 1e-6, 0.05, "m",
       "[V] gait2d's ContactY0 (2 mm, gait2d manual 2.8 and gait2dc.c; not scaled by height)", 1,
       "soft-plus smoothing of the penetration d = (sqrt(y^2 + y0^2) - y)/2"),
    PD("snow.k_lin", OFF(snow.k_lin), 0.0, 0, 1e4, "N/m", "[E] gait2d code's - y term", 1,
       "bidirectional linear normal term -k_lin y (0: off)"),
    PD("snow.mu", OFF(snow.mu), 0.05, 0, 1, "-", SNOW33, 1,
       "ski-snow Coulomb friction coefficient"),
    PD("snow.v0", OFF(snow.v0), 0.1, 1e-4, 10, "m/s", SNOW33, 1,
       "velocity scale of the friction's smoothed sign tanh(vx/v0)"),
    LIMIT("hip", hip_limit, "hip", -30 * DEG, 160 * DEG, 5000, 2 * DEG, 0.1),
    LIMIT("knee", knee_limit, "knee", -160 * DEG, 5 * DEG, 5000, 2 * DEG, 0.1),
    PD("boot.neutral", OFF(boot_moment.neutral), 15 * DEG, -0.5, 0.8, "rad", BOOT34, 1,
       "built-in forward lean: ankle angle (dorsiflexion +) where forward loading starts "
       "(default 15 deg)"),
    PD("boot.k_forward", OFF(boot_moment.k_forward), 7 / DEG, 0, 1e5, "N m/rad", BOOT34, 1,
       "forward (dorsiflexion) loading stiffness (default 7 N m/deg)"),
    PD("boot.k_rear", OFF(boot_moment.k_rear), 35 / DEG, 0, 1e5, "N m/rad", BOOT34, 1,
       "rear-spoiler stiffness beyond the free play (default 35 N m/deg)"),
    PD("boot.free_play", OFF(boot_moment.free_play), 3 * DEG, 0, 0.5, "rad", BOOT34, 1,
       "free play behind the neutral angle before the rear spoiler acts (default 3 deg)"),
    PD("boot.unload_ratio", OFF(boot_moment.unload_ratio), 0.6, 0.05, 1, "-", BOOT34, 1,
       "unloading-branch moment / loading-branch moment at the same angle (1: no hysteresis)"),
    PD("boot.omega0", OFF(boot_moment.omega0), 0.5, 1e-3, 10, "rad/s",
       "[E] 0.5 rad/s: landing ankle speeds are 1-5 rad/s (96-100 % of a branch at 1 rad/s), while "
       "0.1 rad/s switched 40 % of the moment within +-0.1 rad/s, a curvature the NLP must resolve "
       "at every quasi-static instant",
       1, "angular-velocity scale of the smooth loading/unloading blend"),
    PD("boot.smooth", OFF(boot_moment.smooth), 1 * DEG, 1e-4, 0.2, "rad", BOOT34, 1,
       "soft-plus smoothing width of the branches (default 1 deg)"),
    PD("boot.damping", OFF(boot_moment.damping), 0.1, 0, 100, "N m s/rad",
       "[E] as gait2d joint damping", 1, "additional linear ankle damping"),
    PM("fmax", 1, MOFF(fmax), V(1500, 3000, 3000, 1200, 7000, 3000, 4000, 2500), 1, 20000, "N",
       GERR, 0, "maximal isometric force"),
    PM("lceopt", 1, MOFF(lceopt), V(0.102, 0.200, 0.104, 0.081, 0.093, 0.055, 0.055, 0.082), 0.005,
       0.5, "m", GERR, 0, "optimal fibre length"),
    PM("width", 1, MOFF(width), V(1.298, 0.625, 1.197, 1.443, 0.627, 0.888, 1.039, 0.442), 0.05, 3,
       "Lceopt", GERR, 0, "width of the force-length curve"),
    PM("peeslack", 1, MOFF(peeslack), V(1.2, 1.2, 1.2, 1.4, 1.4, 1.2, 1.2, 1.2), 0.5, 3, "Lceopt",
       GERR, 0, "slack length of the parallel elastic element"),
    PM("seeslack", 1, MOFF(seeslack), V(0.142, 0.157, 0.334, 0.398, 0.223, 0.420, 0.245, 0.317),
       0.005, 1.0, "m", GERR, 0, "tendon (SEE) slack length"),
    PM("l0", 1, MOFF(l0), V(0.248, 0.271, 0.383, 0.474, 0.271, 0.487, 0.284, 0.381), 0.02, 1.5, "m",
       GERR, 0, "muscle-tendon length with all angles zero"),
    PM("arm", 3, MOFF(arm),
       V(0.05, 0, 0, -0.062, 0, 0, -0.072, -0.034, 0, 0.034, 0.050, 0, 0, 0.042, 0, 0, -0.020,
         -0.053, 0, 0, -0.053, 0, 0, 0.037),
       -0.2, 0.2, "m", GERR, 0,
       "moment arms (hip, knee, ankle of the own side): Lm = l0 - sum arm_j angle_j"),
    PD("muscle_shared.kpee", OFF(muscle_shared.kpee), 1.0, 0, 100, "Fmax/Lceopt^2", VM32, 0,
       "quadratic PEE stiffness"),
    PD("muscle_shared.umax", OFF(muscle_shared.umax), 0.05, 0.005, 0.3, "-", VM32, 0,
       "tendon strain at Fmax (kSEE = 1/(umax seeslack)^2)"),
    PD("muscle_shared.vmax", OFF(muscle_shared.vmax), 10.0, 1, 30, "Lceopt/s", VM32, 0,
       "maximal shortening velocity"),
    PD("muscle_shared.tact", OFF(muscle_shared.tact), 0.05, 1e-3, 1, "s", VM32, 0,
       "activation time constant (He et al. 1991)"),
    PD("muscle_shared.tdeact", OFF(muscle_shared.tdeact), 0.06, 1e-3, 1, "s", VM32, 0,
       "deactivation time constant (>= tact)"),
    PD("muscle_shared.arel", OFF(muscle_shared.arel), 0.25, 0.05, 1, "-", VM32, 0,
       "Hill's relative a (force-velocity curvature)"),
    PD("muscle_shared.gmax", OFF(muscle_shared.gmax), 1.5, 1.01, 3, "Fmax", VM32, 0,
       "maximal eccentric force"),
    PD("muscle_shared.damping", OFF(muscle_shared.damping), 0.001, 0, 0.1, "Fmax s/Lceopt", VM32, 0,
       "contractile-element damping"),
    PD("muscle_shared.see_lin", OFF(muscle_shared.see_lin), 0.01, 0, 10, "Fmax/m", G2DCODE, 0,
       "linear SEE stiffness (also below slack, keeps the Jacobian regular)"),
    PD("muscle_shared.pee_lin", OFF(muscle_shared.pee_lin), 0.01, 0, 10, "Fmax/m", G2DCODE, 0,
       "linear PEE stiffness per metre of fibre length"),
    PD("environment.gravity", OFF(gravity), 9.81, 0, 30, "m/s^2",
       "gait2d code, docs/PARAMETERS.md section 11", 0, "gravitational acceleration"),
    PD("environment.slope", OFF(slope), 26 * DEG, -M_PI / 3, M_PI / 3, "rad",
       "[E/D] trunk lean 54.9 deg to the vertical (Heinrich et al. 2020) implies 25-30 deg, "
       "docs/PARAMETERS.md section 11",
       1,
       "landing-slope inclination (default 26 deg); gravity is g (sin slope, -cos slope) in the "
       "slope frame"),
};
#define NDEFS ((int)(sizeof defs / sizeof defs[0]))
_Static_assert(LO_PARAM_NSKISEG <= LO_PARAM_ARRAY_MAX, "array entries fit LO_PARAM_ARRAY_MAX");

/* values of a row: its array length, or 1 */
static int row_values(const lo_option *d)
{
    return d->type == LO_OPT_ARRAY ? (int)d->size : 1;
}

void lo_model_params_default(lo_model_params *p)
{
    memset(p, 0, sizeof *p);
    lo_option_defaults(defs, NDEFS, p);
    for (int k = 0; k < NDEFS; k++) {
        const lo_option *d = &defs[k];
        if (!(d->flags & LO_OPT_PER_MUSCLE)) continue;
        int n = row_values(d);
        for (int j = 0; j < LO_PARAM_NMUS; j++)
            memcpy((char *)&p->muscles[j] + d->offset, d->def_v + (j % 8) * n,
                   (size_t)n * sizeof(double));
    }
    lo_knee_params_default(&p->knee);
}

int lo_model_params_count(void)
{
    int n = 0;
    for (int i = 0; i < NDEFS; i++)
        n += (defs[i].flags & LO_OPT_PER_MUSCLE) ? LO_PARAM_NMUS : 1;
    return n;
}

int lo_model_params_info(int i, lo_param_info *out)
{
    if (i < 0) return LO_ENOTFOUND;
    for (int k = 0; k < NDEFS; k++) {
        const lo_option *d = &defs[k];
        int per_muscle = (d->flags & LO_OPT_PER_MUSCLE) != 0;
        int cnt = per_muscle ? LO_PARAM_NMUS : 1;
        if (i >= cnt) {
            i -= cnt;
            continue;
        }
        if (per_muscle) {
            const char *mn = lo_muscle_name(i);
            snprintf(out->name, sizeof out->name, "muscles.%s.%s", mn ? mn : "?", d->name);
            out->offset = OFF(muscles) + (size_t)i * sizeof(lo_muscle_params) + d->offset;
        } else {
            snprintf(out->name, sizeof out->name, "%s", d->name);
            out->offset = d->offset;
        }
        out->row = d;
        out->type = d->type;
        out->n = row_values(d);
        out->min = d->min;
        out->max = d->max;
        out->unit = d->unit;
        out->provenance = d->source;
        out->is_estimate = (d->flags & LO_OPT_ESTIMATE) != 0;
        out->doc = d->doc;
        return 0;
    }
    return LO_ENOTFOUND;
}

int lo_model_params_find(const char *name)
{
    lo_param_info info;
    int n = lo_model_params_count();
    for (int i = 0; i < n; i++)
        if (lo_model_params_info(i, &info) == 0 && !strcmp(info.name, name)) return i;
    return -1;
}

double *lo_model_params_value(lo_model_params *p, const lo_param_info *info)
{
    return (double *)((char *)p + info->offset);
}

const double *lo_model_params_cvalue(const lo_model_params *p, const lo_param_info *info)
{
    return (const double *)((const char *)p + info->offset);
}

/* "muscles.vasti_r.arm" + index 1 -> "/muscles/vasti_r/arm/1" (index < 0: no index). */
static void name_to_pointer(const char *name, int index, char *buf, size_t n)
{
    size_t k = 0;
    if (k + 1 < n) buf[k++] = '/';
    for (const char *c = name; *c && k + 1 < n; c++)
        buf[k++] = *c == '.' ? '/' : *c;
    buf[k] = 0;
    if (index >= 0) snprintf(buf + k, n - k, "/%d", index);
}

void lo_model_params_row(const lo_param_info *info, lo_option *row)
{
    *row = *info->row;
    row->name = info->name;
    row->offset = info->offset;
    row->flags &= ~LO_OPT_PER_MUSCLE;
}

int lo_model_params_validate(const lo_model_params *p, lo_error *err)
{
    lo_param_info info;
    lo_option row;
    char ptr[LO_ERROR_POINTER_MAX];
    int n = lo_model_params_count();
    for (int i = 0; i < n; i++) {
        lo_model_params_info(i, &info);
        lo_model_params_row(&info, &row);
        name_to_pointer(info.name, -1, ptr, sizeof ptr);
        int rc = lo_option_check(&row, p, row.max, ptr, err);
        if (rc) return rc;
    }
    /* cross-field rules */
    const lo_joint_limit *lim[2] = {&p->hip_limit, &p->knee_limit};
    static const char *limname[2] = {"/limits/hip/max", "/limits/knee/max"};
    for (int k = 0; k < 2; k++)
        if (!(lim[k]->max > lim[k]->min))
            return lo_error_set(err, LO_EINVAL, limname[k],
                                "the joint limit's max (%g rad) must be above its min (%g rad)",
                                lim[k]->max, lim[k]->min);
    if (!(p->snow.damping * p->snow.damping_speed < 1.0))
        return lo_error_set(err, LO_EINVAL, "/snow/damping_speed",
                            "snow.damping x snow.damping_speed (%g s/m x %g m/s) must be below 1: "
                            "the rate factor 1 + c vs tanh(-vy/vs) would turn negative and pull a "
                            "ski segment leaving the snow",
                            p->snow.damping, p->snow.damping_speed);
    if (p->muscle_shared.tact > p->muscle_shared.tdeact)
        return lo_error_set(err, LO_EINVAL, "/muscle_shared/tact",
                            "tact (%g s) must not exceed tdeact (%g s): He et al. 1991 needs "
                            "c1 = 1/tact - 1/tdeact >= 0",
                            p->muscle_shared.tact, p->muscle_shared.tdeact);
    return lo_knee_params_validate(&p->knee, "/knee", err);
}

/* ---- derived geometry ------------------------------------------------------------------- */

void lo_model_segment_geom(const lo_model_params *p, enum lo_segment_kind k, lo_segment_geom *out)
{
    /* gait2d code's Scale rules (docs/PARAMETERS.md section 3) */
    double sm = p->body_mass / 75.0, sl = p->body_height / 1.8;
    const lo_segment_geom *r = &p->segref[k];
    out->mass = r->mass * sm;
    out->inertia = r->inertia * sm * sl * sl;
    out->cm[0] = r->cm[0] * sl;
    out->cm[1] = r->cm[1] * sl;
    out->length = r->length * sl;
}

void lo_model_ski_segment_geom(const lo_model_params *p, int i, lo_segment_geom *out)
{
    double l = p->ski.length / LO_PARAM_NSKISEG;
    double m = (i >= 0 && i < LO_PARAM_NSKISEG) ? p->ski.seg_mass[i] : 0.0;
    out->mass = m;
    out->inertia = m * l * l / 12.0;
    out->cm[0] = 0.5 * l;
    out->cm[1] = p->ski.cm_y;
    out->length = l;
}

void lo_model_foot_body_geom(const lo_model_params *p, lo_segment_geom *out)
{
    lo_segment_geom foot, ski;
    lo_model_segment_geom(p, LO_SEG_FOOT, &foot);
    lo_model_ski_segment_geom(p, LO_PARAM_MIDSEG, &ski);
    double m[4] = {foot.mass, p->boot.mass, p->binding.mass, ski.mass};
    double I[4] = {foot.inertia, p->boot.inertia, p->binding.inertia, ski.inertia};
    double c[4][2] = {{foot.cm[0], foot.cm[1]},
                      {p->boot.cm[0], p->boot.cm[1]},
                      {p->binding.cm[0], p->binding.cm[1]},
                      {p->ski.center_x, p->ski.base_y + p->ski.cm_y}};
    double M = 0, C[2] = {0, 0};
    for (int k = 0; k < 4; k++) {
        M += m[k];
        C[0] += m[k] * c[k][0];
        C[1] += m[k] * c[k][1];
    }
    C[0] /= M;
    C[1] /= M;
    double J = 0;
    for (int k = 0; k < 4; k++) {
        double dx = c[k][0] - C[0], dy = c[k][1] - C[1];
        J += I[k] + m[k] * (dx * dx + dy * dy); /* parallel axes */
    }
    out->mass = M;
    out->inertia = J;
    out->cm[0] = C[0];
    out->cm[1] = C[1];
    out->length = foot.length;
}

double lo_model_ski_joint_damping(const lo_model_params *p, int j)
{
    return (j >= 0 && j < LO_PARAM_NSKIJOINT) ? p->ski.damping_time * p->ski.joint_k[j] : 0.0;
}

double lo_model_params_body_weight(const lo_model_params *p)
{
    return p->body_mass * p->gravity;
}

double lo_model_params_total_mass(const lo_model_params *p)
{
    double m = p->body_mass + 2.0 * (p->boot.mass + p->binding.mass);
    for (int i = 0; i < LO_PARAM_NSKISEG; i++)
        m += 2.0 * p->ski.seg_mass[i];
    return m;
}

/* ---- hash and estimates ----------------------------------------------------------------- */

static uint64_t fnv_table(uint64_t h, const lo_knee_table *t)
{
    h = lo_fnv1a_double(h, t->n);
    for (int i = 0; i < t->n && i < LO_KNEE_TABLE_MAX; i++) {
        h = lo_fnv1a_double(h, t->theta[i]);
        h = lo_fnv1a_double(h, t->value[i]);
    }
    h = lo_fnv1a_double(h, t->below);
    return lo_fnv1a_double(h, t->above);
}

void lo_model_params_hash(const lo_model_params *p, char hex[17])
{
    uint64_t h = LO_FNV64_OFFSET;
    lo_param_info info;
    int n = lo_model_params_count();
    for (int i = 0; i < n; i++) {
        lo_model_params_info(i, &info);
        h = lo_fnv1a(h, info.name, strlen(info.name) + 1);
        const double *v = lo_model_params_cvalue(p, &info);
        for (int j = 0; j < info.n; j++)
            h = lo_fnv1a_double(h, v[j]);
    }
    h = lo_fnv1a(h, "knee", 5);
    h = fnv_table(h, &p->knee.phi_q);
    h = fnv_table(h, &p->knee.phi_h);
    h = fnv_table(h, &p->knee.f0);
    h = fnv_table(h, &p->knee.f100);
    h = lo_fnv1a_double(h, p->knee.phi_g);
    h = lo_fnv1a_double(h, p->knee.phi_tf);
    h = lo_fnv1a_double(h, p->knee.acl_smooth);
    snprintf(hex, 17, "%016llx", (unsigned long long)h);
}

void lo_model_params_estimates(void (*fn)(const lo_param_info *info, void *ctx), void *ctx)
{
    lo_param_info info;
    int n = lo_model_params_count();
    for (int i = 0; i < n; i++)
        if (lo_model_params_info(i, &info) == 0 && info.is_estimate) fn(&info, ctx);
}
