/*
 * model_names.c: the names of the skier's coordinates, muscles, states and bodies, and the
 * paper's moment signs (model_names.h). Names after OpenSim's gait2392; a state is named by its
 * block and its coordinate or muscle ("q/knee_angle_r", "lce/vasti_l").
 */
#include "model_names.h"

#include <string.h>

static const char *const coord_names[LO_NQ] = {
    "trunk_tx",      "trunk_ty",      "trunk_tilt",   "hip_flexion_r", "knee_angle_r",
    "ankle_angle_r", "hip_flexion_l", "knee_angle_l", "ankle_angle_l", "ski_r_joint1",
    "ski_r_joint2",  "ski_r_joint3",  "ski_r_joint4", "ski_r_joint5",  "ski_r_joint6",
    "ski_r_joint7",  "ski_r_joint8",  "ski_l_joint1", "ski_l_joint2",  "ski_l_joint3",
    "ski_l_joint4",  "ski_l_joint5",  "ski_l_joint6", "ski_l_joint7",  "ski_l_joint8"};

static const char *const muscle_names[LO_NMUS] = {
    "iliopsoas_r", "glutei_r",        "hamstrings_r", "rectus_femoris_r",
    "vasti_r",     "gastrocnemius_r", "soleus_r",     "tibialis_anterior_r",
    "iliopsoas_l", "glutei_l",        "hamstrings_l", "rectus_femoris_l",
    "vasti_l",     "gastrocnemius_l", "soleus_l",     "tibialis_anterior_l"};

static const char *const state_names[LO_NX] = {"q/trunk_tx",         "q/trunk_ty",
                                               "q/trunk_tilt",       "q/hip_flexion_r",
                                               "q/knee_angle_r",     "q/ankle_angle_r",
                                               "q/hip_flexion_l",    "q/knee_angle_l",
                                               "q/ankle_angle_l",    "q/ski_r_joint1",
                                               "q/ski_r_joint2",     "q/ski_r_joint3",
                                               "q/ski_r_joint4",     "q/ski_r_joint5",
                                               "q/ski_r_joint6",     "q/ski_r_joint7",
                                               "q/ski_r_joint8",     "q/ski_l_joint1",
                                               "q/ski_l_joint2",     "q/ski_l_joint3",
                                               "q/ski_l_joint4",     "q/ski_l_joint5",
                                               "q/ski_l_joint6",     "q/ski_l_joint7",
                                               "q/ski_l_joint8",     "qdot/trunk_tx",
                                               "qdot/trunk_ty",      "qdot/trunk_tilt",
                                               "qdot/hip_flexion_r", "qdot/knee_angle_r",
                                               "qdot/ankle_angle_r", "qdot/hip_flexion_l",
                                               "qdot/knee_angle_l",  "qdot/ankle_angle_l",
                                               "qdot/ski_r_joint1",  "qdot/ski_r_joint2",
                                               "qdot/ski_r_joint3",  "qdot/ski_r_joint4",
                                               "qdot/ski_r_joint5",  "qdot/ski_r_joint6",
                                               "qdot/ski_r_joint7",  "qdot/ski_r_joint8",
                                               "qdot/ski_l_joint1",  "qdot/ski_l_joint2",
                                               "qdot/ski_l_joint3",  "qdot/ski_l_joint4",
                                               "qdot/ski_l_joint5",  "qdot/ski_l_joint6",
                                               "qdot/ski_l_joint7",  "qdot/ski_l_joint8",
                                               "a/iliopsoas_r",      "a/glutei_r",
                                               "a/hamstrings_r",     "a/rectus_femoris_r",
                                               "a/vasti_r",          "a/gastrocnemius_r",
                                               "a/soleus_r",         "a/tibialis_anterior_r",
                                               "a/iliopsoas_l",      "a/glutei_l",
                                               "a/hamstrings_l",     "a/rectus_femoris_l",
                                               "a/vasti_l",          "a/gastrocnemius_l",
                                               "a/soleus_l",         "a/tibialis_anterior_l",
                                               "lce/iliopsoas_r",    "lce/glutei_r",
                                               "lce/hamstrings_r",   "lce/rectus_femoris_r",
                                               "lce/vasti_r",        "lce/gastrocnemius_r",
                                               "lce/soleus_r",       "lce/tibialis_anterior_r",
                                               "lce/iliopsoas_l",    "lce/glutei_l",
                                               "lce/hamstrings_l",   "lce/rectus_femoris_l",
                                               "lce/vasti_l",        "lce/gastrocnemius_l",
                                               "lce/soleus_l",       "lce/tibialis_anterior_l"};

static const char *const body_names[LO_NBODY] = {
    "trunk",      "thigh_r",    "shank_r",    "foot_r",     "thigh_l",    "shank_l",
    "foot_l",     "ski_r_seg1", "ski_r_seg2", "ski_r_seg3", "ski_r_seg4", "ski_r_seg6",
    "ski_r_seg7", "ski_r_seg8", "ski_r_seg9", "ski_l_seg1", "ski_l_seg2", "ski_l_seg3",
    "ski_l_seg4", "ski_l_seg6", "ski_l_seg7", "ski_l_seg8", "ski_l_seg9"};

const char *lo_body_name(int b)
{
    return b >= 0 && b < LO_NBODY ? body_names[b] : NULL;
}

const char *lo_coord_name(int i)
{
    return i >= 0 && i < LO_NQ ? coord_names[i] : NULL;
}

const char *lo_coord_unit(int i)
{
    if (i < 0 || i >= LO_NQ) return NULL;
    return i < 2 ? "m" : "rad";
}

const char *lo_muscle_name(int j)
{
    return j >= 0 && j < LO_NMUS ? muscle_names[j] : NULL;
}

const char *lo_state_name(int k)
{
    return k >= 0 && k < LO_NX ? state_names[k] : NULL;
}

int lo_coord_index(const char *name)
{
    if (!name) return -1;
    for (int i = 0; i < LO_NQ; i++)
        if (strcmp(name, coord_names[i]) == 0) return i;
    return -1;
}

int lo_muscle_index(const char *name)
{
    if (!name) return -1;
    for (int i = 0; i < LO_NMUS; i++)
        if (strcmp(name, muscle_names[i]) == 0) return i;
    return -1;
}

int lo_model_paper_moment_sign(int i)
{
    switch (i) {
    case LO_Q_HIP_R:
    case LO_Q_HIP_L:
    case LO_Q_ANKLE_R:
    case LO_Q_ANKLE_L:
        return -1;
    case LO_Q_KNEE_R:
    case LO_Q_KNEE_L:
        return 1;
    default:
        return 0;
    }
}

int lo_row_kind(int r)
{
    if (r < LO_F_KIN || r >= LO_NX) return -1;
    return r < LO_F_MB ? LO_ROW_KINEMATICS
           : r < LO_F_ACT ? LO_ROW_MULTIBODY
           : r < LO_F_CON ? LO_ROW_ACTIVATION
                          : LO_ROW_CONTRACTION;
}

const char *lo_row_kind_name(int kind)
{
    static const char *const names[] = {"kinematics", "multibody", "activation", "contraction"};
    return kind >= 0 && kind < 4 ? names[kind] : NULL;
}

int lo_row_item(int r)
{
    static const int first[] = {LO_F_KIN, LO_F_MB, LO_F_ACT, LO_F_CON};
    int k = lo_row_kind(r);
    return k < 0 ? -1 : r - first[k];
}
