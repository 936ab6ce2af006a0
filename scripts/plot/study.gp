# study.gp: the figures of Heinrich et al. (2020) from two extracted result tables.
# Called by scripts/plot_study.sh, which sets A, B (tables), OUT (directory), EXT (png|svg),
# TERM (a terminal format with two %d for width and height), TPEAK (time of the first result's
# peak ACL force [s] or "NaN"), SLOPE (landing slope [deg]), SWEEP (CSV or ""), LA, LB (labels),
# QS (1: the first table has the quasi-static moments, columns 44-49).
# Table columns (plot_study.sh, cols): 1 time; 2-3 F_ACL r, l [BW]; 4 trunk lean; 5-7 right hip,
# knee, ankle [deg]; 8-10 left; 11-13 right hip, knee, ankle moments [N m/kg]; 14-16 left;
# 17-24 right activations, 25-32 left (iliopsoas, glutei, hamstrings, rectus femoris, vasti,
# gastrocnemius, soleus, tibialis anterior); 33-36 snow r, l, total normal, total tangential
# [BW]; 37-43 data trunk_tilt, hip_r, knee_r, ankle_r, hip_l, knee_l, ankle_l [rad, model signs];
# 44-49 the quasi-static parts of the moments in 11-16 [N m/kg].

set datafile missing "NaN"
set style line 1 lc rgb "#1f4e9c" lw 2 dt 1
set style line 2 lc rgb "#c0392b" lw 2 dt 2
set style line 3 lc rgb "#555555" lw 1 dt 3
set grid lc rgb "#dddddd"
set xlabel "time after touchdown [s]"
set key top right font ",8" samplen 3
r2d = 180.0 / pi
have_peak = (TPEAK ne "NaN")
tp = have_peak ? real(TPEAK) : 0

VLINE = have_peak ? sprintf("set arrow 1 from first %g, graph 0 to first %g, graph 1 nohead lc rgb '#888888' dt 4", tp, tp) : "unset arrow 1"
setterm(w, h, name) = sprintf("set terminal %s noenhanced; set output '%s/%s.%s'", sprintf(TERM, w, h), OUT, name, EXT)
set autoscale xfix

# ---- Figure 1: ACL force ------------------------------------------------------------------
eval setterm(900, 380, "fig1_acl")
set multiplot layout 1, 2 title "ACL force (solid: ".LA.", dashed: ".LB.")"
eval VLINE
set ylabel "F_ACL [BW]"
set title "right knee"
plot A u 1:2 w l ls 1 t LA, B u 1:2 w l ls 2 t LB
set title "left knee"
plot A u 1:3 w l ls 1 t LA, B u 1:3 w l ls 2 t LB
unset multiplot
unset output

# ---- Figure 2: trunk lean and joint angles ------------------------------------------------
eval setterm(900, 1000, "fig2_angles")
set multiplot layout 4, 2 title "trunk lean and joint angles (dotted: tracking data)"
eval VLINE
set key font ",7"
do for [side = 0:1] {
    set title (side == 0 ? "right leg" : "left leg") . ": trunk lean to the vertical"
    set ylabel "[deg]"
    plot A u 1:4 w l ls 1 t LA, B u 1:4 w l ls 2 t LB, A u 1:(-column(37) * r2d + SLOPE) w l ls 3 t "data"
}
# rows hip, knee, ankle; the data in the paper's convention (knee flexion = -knee_angle)
names = "hip\\ flexion knee\\ flexion ankle\\ dorsiflexion"
do for [j = 0:2] {
    do for [side = 0:1] {
        c = 5 + 3 * side + j
        d = 38 + 3 * side + j
        sg = (j == 1) ? -1 : 1
        set title (side == 0 ? "right " : "left ") . (j == 0 ? "hip flexion" : j == 1 ? "knee flexion" : "ankle dorsiflexion")
        plot A u 1:c w l ls 1 t LA, B u 1:c w l ls 2 t LB, A u 1:(sg * column(d) * r2d) w l ls 3 t "data"
    }
}
unset multiplot
unset output
set key font ",8"

# ---- Figure 3: joint moments ----------------------------------------------------------------
eval setterm(900, 800, "fig3_moments")
set multiplot layout 3, 2 title "joint moments (+: hip extension, knee extension, ankle plantarflexion)"
eval VLINE
set ylabel "[N m/kg]"
do for [j = 0:2] {
    do for [side = 0:1] {
        c = 11 + 3 * side + j
        set title (side == 0 ? "right " : "left ") . (j == 0 ? "hip" : j == 1 ? "knee" : "ankle")
        if (QS) {
            plot A u 1:c w l ls 1 t LA, B u 1:c w l ls 2 t LB, A u 1:(column(c + 33)) w l ls 3 t LA." quasi-static"
        } else {
            plot A u 1:c w l ls 1 t LA, B u 1:c w l ls 2 t LB
        }
    }
}
unset multiplot
unset output

# ---- Figure 4: activations -------------------------------------------------------------------
eval setterm(900, 1500, "fig4_activations")
set multiplot layout 8, 2 title "muscle activations" margins 0.08, 0.98, 0.04, 0.95 spacing 0.06, 0.025
eval VLINE
set ylabel "a"
set yrange [0:*]
set key font ",7"
mus = "iliopsoas glutei hamstrings rectus_femoris vasti gastrocnemius soleus tibialis_anterior"
do for [j = 1:8] {
    do for [side = 0:1] {
        c = 17 + 8 * side + (j - 1)
        set title word(mus, j) . (side == 0 ? " (right)" : " (left)") offset 0, -0.6
        if (j == 8) { set xlabel "time after touchdown [s]"; set format x "% g" } else { unset xlabel; set format x "" }
        plot A u 1:c w l ls 1 t LA, B u 1:c w l ls 2 t LB
    }
}
unset multiplot
unset output
set format x "% g"
set yrange [*:*]
set xlabel "time after touchdown [s]"
set key font ",8"

# ---- Figure 5: snow forces -------------------------------------------------------------------
eval setterm(900, 700, "fig5_snow")
set multiplot layout 2, 2 title "snow forces"
eval VLINE
set ylabel "[BW]"
set title "normal, right ski"
plot A u 1:33 w l ls 1 t LA, B u 1:33 w l ls 2 t LB
set title "normal, left ski"
plot A u 1:34 w l ls 1 t LA, B u 1:34 w l ls 2 t LB
set title "normal, total"
plot A u 1:35 w l ls 1 t LA, B u 1:35 w l ls 2 t LB
set title "tangential, total"
plot A u 1:36 w l ls 1 t LA, B u 1:36 w l ls 2 t LB
unset multiplot
unset output

# ---- Figure 6: the weight study ----------------------------------------------------------
if (SWEEP ne "") {
    eval setterm(700, 450, "fig6_sweep")
    unset arrow 1
    set datafile separator ","
    set key autotitle columnhead
    set title "peak ACL force vs the ACL weight w (w = 0 drawn at 0.01)"
    set xlabel "w"
    set ylabel "peak [BW]"
    set logscale x
    set xrange [0.005:*]
    wx(w) = (w > 0 ? w : 0.01)
    plot SWEEP u (wx($1)):2 w lp ls 1 pt 7 t "right knee", SWEEP u (wx($1)):3 w lp ls 2 pt 5 t "left knee"
    unset output
}
