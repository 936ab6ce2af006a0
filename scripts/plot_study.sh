#!/usr/bin/env bash
# plot_study.sh: the figures of Heinrich et al. (2020) from two landopt result CSVs.
#
#   scripts/plot_study.sh [--format png|svg] [--slope DEG] [--sweep SWEEP.csv] \
#                         BASELINE.csv MINIMIZED.csv OUTDIR
#
# BASELINE.csv and MINIMIZED.csv are single-solve results in landopt's CSV form (api/result.h:
# a "time,<series>" header, a units row, one row per node; series named as in api/FORMATS.md),
# e.g. `landopt study -o DIR` writes DIR/baseline.csv and DIR/minimize_acl.csv. Any two results
# work (two baselines, two weights of a sweep, ...): the first is drawn solid, the second dashed.
# Writes into OUTDIR:
#   fig1_acl.<fmt>          ACL force [BW] of the right and left knee (paper Figure 1)
#   fig2_angles.<fmt>       trunk lean and hip, knee, ankle angles [deg], right and left columns,
#                           the tracking data dotted (Figure 2)
#   fig3_moments.<fmt>      hip, knee, ankle moments [N m/kg], paper signs (hip ext., knee ext.,
#                           ankle plantarflexion positive) (Figure 3); dotted, the first
#                           result's quasi-static part (gravity, snow, velocity terms; the gap
#                           to its solid line is the segments' inertia)
#   fig4_activations.<fmt>  the 16 activations, right and left columns (Figure 4)
#   fig5_snow.<fmt>         snow normal force per ski and in total, tangential total [BW]
#   fig6_sweep.<fmt>        peak ACL force vs the weight w (only with --sweep: a CSV with the
#                           columns w,peak_acl_r_bw,peak_acl_l_bw,peak_grf_bw)
# Time 0 is touchdown; the vertical line marks the first result's time of peak ACL force (the
# larger of the two knees). --slope: the landing slope [deg] used to turn the data's trunk_tilt
# into trunk lean from the vertical (default 26, the model's default). A series a CSV lacks is
# left out of its panel. Needs gnuplot (gnuplot-nox) and awk.
set -euo pipefail

fmt=png
slope=26
sweep=""
while [[ $# -gt 0 ]]; do
    case "$1" in
    --format) fmt="$2"; shift 2 ;;
    --slope) slope="$2"; shift 2 ;;
    --sweep) sweep="$2"; shift 2 ;;
    -h | --help) sed -n '2,29p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --) shift; break ;;
    -*) echo "plot_study.sh: unknown option $1 (--help)" >&2; exit 2 ;;
    *) break ;;
    esac
done
if [[ $# -ne 3 ]]; then
    echo "usage: plot_study.sh [--format png|svg] [--slope DEG] [--sweep SWEEP.csv] BASELINE.csv MINIMIZED.csv OUTDIR" >&2
    exit 2
fi
case "$fmt" in png | svg) ;; *) echo "plot_study.sh: --format is png or svg" >&2; exit 2 ;; esac
[[ "$slope" =~ ^-?[0-9]+([.][0-9]+)?$ ]] || { echo "plot_study.sh: --slope must be a number" >&2; exit 2; }
base="$1" mini="$2" out="$3"
for f in "$base" "$mini" ${sweep:+"$sweep"}; do
    [[ -r "$f" ]] || { echo "plot_study.sh: cannot read $f" >&2; exit 2; }
done
command -v gnuplot >/dev/null || { echo "plot_study.sh: gnuplot is not installed (apt-get install gnuplot-nox)" >&2; exit 2; }
mkdir -p "$out"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# The columns the figures need, in this order (column k+1 of the extracted file); absent -> NaN.
cols=(time knee_r/F_acl_bw knee_l/F_acl_bw
    angle/trunk_lean_deg angle/hip_flexion_r_deg angle/knee_flexion_r_deg angle/ankle_dorsiflexion_r_deg
    angle/hip_flexion_l_deg angle/knee_flexion_l_deg angle/ankle_dorsiflexion_l_deg
    moment/hip_r_nm_per_kg moment/knee_r_nm_per_kg moment/ankle_r_nm_per_kg
    moment/hip_l_nm_per_kg moment/knee_l_nm_per_kg moment/ankle_l_nm_per_kg
    a/iliopsoas_r a/glutei_r a/hamstrings_r a/rectus_femoris_r a/vasti_r a/gastrocnemius_r a/soleus_r a/tibialis_anterior_r
    a/iliopsoas_l a/glutei_l a/hamstrings_l a/rectus_femoris_l a/vasti_l a/gastrocnemius_l a/soleus_l a/tibialis_anterior_l
    snow/r_normal_bw snow/l_normal_bw snow/total_normal_bw snow/total_tangential_bw
    data/trunk_tilt data/hip_flexion_r data/knee_angle_r data/ankle_angle_r
    data/hip_flexion_l data/knee_angle_l data/ankle_angle_l
    moment/hip_r_quasistatic_nm_per_kg moment/knee_r_quasistatic_nm_per_kg moment/ankle_r_quasistatic_nm_per_kg
    moment/hip_l_quasistatic_nm_per_kg moment/knee_l_quasistatic_nm_per_kg moment/ankle_l_quasistatic_nm_per_kg)

# extract FILE -> whitespace table of the columns above (header and units rows dropped)
extract() {
    awk -F, -v want="${cols[*]}" '
        /^#/ { next }
        !hdr { n = split(want, w, " "); for (j = 1; j <= NF; j++) idx[$j] = j
               for (k = 1; k <= n; k++) src[k] = (w[k] in idx) ? idx[w[k]] : 0
               if (!src[1]) { print "no time column" > "/dev/stderr"; exit 3 }
               hdr = 1; next }
        $1 !~ /^[-+0-9.]/ { next }   # the units row
        { line = ""
          for (k = 1; k <= n; k++) {
              v = src[k] ? $(src[k]) : "NaN"
              if (v !~ /^[-+]?([0-9]+[.]?[0-9]*|[.][0-9]+)([eE][-+]?[0-9]+)?$/) v = "NaN"  # nan, null, ""
              line = line (k > 1 ? " " : "") v
          }
          print line }' "$1"
}
extract "$base" >"$tmp/a.dat" || { echo "plot_study.sh: $base is not a landopt result CSV" >&2; exit 3; }
extract "$mini" >"$tmp/b.dat" || { echo "plot_study.sh: $mini is not a landopt result CSV" >&2; exit 3; }
[[ -s "$tmp/a.dat" && -s "$tmp/b.dat" ]] || { echo "plot_study.sh: a result CSV has no rows" >&2; exit 3; }

# time of the first result's peak ACL force (larger knee)
tpeak="$(awk '{ for (k = 2; k <= 3; k++) if ($k != "NaN" && ($k + 0 > best || !set)) { best = $k + 0; t = $1; set = 1 } }
             END { if (set) print t; else print "NaN" }' "$tmp/a.dat")"

if [[ "$fmt" == png ]]; then
    term="pngcairo size %d,%d font 'DejaVu Sans,10'"
else
    term="svg size %d,%d dynamic font 'DejaVu Sans,11'"
fi
# the quasi-static moments are drawn when the first CSV has them (results before they existed do not)
qs=0
grep -v '^#' "$base" | head -1 | grep -q 'moment/knee_r_quasistatic_nm_per_kg' && qs=1
gnuplot -e "QS=$qs; A='$tmp/a.dat'; B='$tmp/b.dat'; OUT='$out'; EXT='$fmt'; TERM=\"$term\"; TPEAK='$tpeak'; SLOPE=$slope; SWEEP='$sweep'; LA='$(basename "$base" .csv)'; LB='$(basename "$mini" .csv)'" \
    "$here/plot/study.gp"
ls "$out"/fig*."$fmt"
