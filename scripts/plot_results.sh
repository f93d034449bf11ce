#!/usr/bin/env bash
# Regenerates the figures of docs/results.md: runs the paper-reproduction examples
# (examples/NN_*.cpp) of a Release build, which write their CSVs, and plots them with gnuplot
# into docs/img/NN_*.png.
#
#   scripts/plot_results.sh [BUILD_DIR]      (default: build/release)
#
# The build must have the examples: cmake --build BUILD_DIR --target vfix_example_01_dot_vf …
# (or the default target). Needs gnuplot with the pngcairo terminal (Debian: gnuplot-nox).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build/release}"
[[ "$build" = /* ]] || build="$root/$build"
out="$root/docs/img"
csv="$build/examples/results"
mkdir -p "$out" "$csv"

examples=(01_dot_vf 02_direction_vf 03_line_vf 04_spin_vf 05_plane_vf 06_sphere_vf 07_rcm_vf)
for e in "${examples[@]}"; do
  exe="$build/examples/vfix_example_$e"
  if [[ ! -x "$exe" ]]; then
    echo "plot_results.sh: $exe not built (cmake --build $build --target vfix_example_$e)" >&2
    exit 2
  fi
  echo "== $e"
  "$exe" "$csv/$e.csv"
done

command -v gnuplot > /dev/null || { echo "plot_results.sh: gnuplot not found" >&2; exit 2; }

common='set datafile separator ","
set terminal pngcairo size 1200,460 font "DejaVu Sans,10"
set grid lc rgb "#dddddd"
set key top right font ",9"'

# 01 — dot VF: approach (log error) and the pushed hold (error vs ε, ε/cos θ).
gnuplot <<EOF
$common
set output "$out/01_dot_vf.png"
set multiplot layout 1,2 title "01 dot VF, retinal robot, ε = 1e-4 mm (paper Figs. 6-7)"
set logscale y
set format y "10^{%L}"
set xlabel "cycle (1 kHz)"; set ylabel "distance to the target [mm]"
set title "approach, nonlinear (linear and exact coincide)"
plot for [s in "0.5 1 2 3 4 5 6 7"] "$csv/01_dot_vf.csv" skip 1 \
  using (strcol(1) eq "nonlinear" && \$2 == s+0 && \$4 == 1 ? \$3 : 1/0):8 with lines lw 1.5 title s." mm"
unset logscale y; set format y "%g"
set title "pushed outward at 1 mm/s (phase 2): resting on the form's boundary"
set ylabel "distance [µm]"
set yrange [0.095:0.11]
plot "$csv/01_dot_vf.csv" skip 1 using (strcol(1) eq "linear" && \$4 == 2 ? \$3 : 1/0):(\$8*1e3) with points pt 7 ps 0.3 lc rgb "#d62728" title "linear 12×12 (≤ ε/cos θ)", \
     "" skip 1 using (strcol(1) eq "exact" && \$4 == 2 ? \$3 : 1/0):(\$8*1e3) with points pt 7 ps 0.3 lc rgb "#1f77b4" title "exact", \
     "" skip 1 using (strcol(1) eq "nonlinear" && \$4 == 2 ? \$3 : 1/0):(\$8*1e3) with points pt 6 ps 0.5 lc rgb "#2ca02c" title "nonlinear", \
     0.1 with lines dt 2 lc rgb "black" title "ε"
unset multiplot
EOF

# 02 — direction VF.
gnuplot <<EOF
$common
set output "$out/02_direction_vf.png"
set multiplot layout 1,2 title "02 direction VF, Cartesian tool, target (1,1,0)/√2, ε = 1e-4 rad (paper Figs. 9-10)"
set logscale y
set format y "10^{%L}"
set xlabel "cycle (1 kHz)"; set ylabel "angle to the target [°]"
set title "approach, nonlinear (linear and exact coincide)"
plot for [s in "10 20 40 60 90 120"] "$csv/02_direction_vf.csv" skip 1 \
  using (strcol(1) eq "nonlinear" && \$2 == s+0 && \$4 == 1 ? \$3 : 1/0):8 with lines lw 1.5 title s."°"
unset logscale y; set format y "%g"
set title "turned away at 0.1 rad/s (phase 2)"
set ylabel "angle [10^{-3} °]"
set yrange [5.5:6.1]
plot "$csv/02_direction_vf.csv" skip 1 using (strcol(1) eq "linear" && \$4 == 2 ? \$3 : 1/0):(\$8*1e3) with points pt 7 ps 0.3 lc rgb "#d62728" title "linear, 12 directions", \
     "" skip 1 using (strcol(1) eq "exact" && \$4 == 2 ? \$3 : 1/0):(\$8*1e3) with points pt 7 ps 0.3 lc rgb "#1f77b4" title "exact", \
     "" skip 1 using (strcol(1) eq "nonlinear" && \$4 == 2 ? \$3 : 1/0):(\$8*1e3) with points pt 6 ps 0.5 lc rgb "#2ca02c" title "nonlinear", \
     5.7296 with lines dt 2 lc rgb "black" title "ε"
unset multiplot
EOF

# 03 — line VF on the three-link arm.
gnuplot <<EOF
$common
set output "$out/03_line_vf.png"
set multiplot layout 1,2 title "03 line VF, planar three-link arm, ε = 10 µm, input 20 mm/s at 45° (paper Fig. 11)"
set xlabel "x [mm]"; set ylabel "y [mm]"
set title "tip path (exact) and the line"
set size ratio -1
plot [440:470] "$csv/03_line_vf.csv" skip 1 using (strcol(1) eq "exact" ? \$3 : 1/0):4 with lines lw 2 title "tip", \
     150 - 0.5*(x - 450) with lines dt 2 lc rgb "black" title "line"
set size noratio
set title "distance from the line"
set xlabel "cycle"; set ylabel "[µm]"
set yrange [0:12]
plot "$csv/03_line_vf.csv" skip 1 using (strcol(1) eq "linear" ? \$2 : 1/0):5 with lines lw 2 title "linear", \
     "" skip 1 using (strcol(1) eq "exact" ? \$2 : 1/0):5 with lines lw 1 title "exact", \
     "" skip 1 using (strcol(1) eq "nonlinear" ? \$2 : 1/0):5 with lines dt 3 lw 2 title "nonlinear", \
     10 with lines dt 2 lc rgb "black" title "ε"
unset multiplot
EOF

# 04 — spin VF.
gnuplot <<EOF
$common
set output "$out/04_spin_vf.png"
set multiplot layout 1,2 title "04 spin VF, l_d = z, ε = 1e-3 rad, input 2° per cycle about l_d (paper Fig. 12)"
set xlabel "cycle"; set ylabel "axis out of the plane ⊥ l_d [°]"
set title "starting 20° off-perpendicular"
plot "$csv/04_spin_vf.csv" skip 1 using (strcol(1) eq "linear" ? \$2 : 1/0):6 with lines lw 2 title "linear", \
     "" skip 1 using (strcol(1) eq "exact" ? \$2 : 1/0):6 with lines lw 1 title "exact", \
     "" skip 1 using (strcol(1) eq "nonlinear" ? \$2 : 1/0):6 with lines dt 3 lw 2 title "nonlinear"
set title "the axis (exact): x–y components"
set size ratio -1
set xlabel "axis x"; set ylabel "axis y"
plot "$csv/04_spin_vf.csv" skip 1 using (strcol(1) eq "exact" ? \$3 : 1/0):4 with linespoints pt 7 ps 0.3 title "axis tip"
unset multiplot
EOF

# 05 — plane VF.
gnuplot <<EOF
$common
set output "$out/05_plane_vf.png"
set multiplot layout 1,2 title "05 plane VF, retinal robot, n = (0,1,1)/√2, ε = 10 µm, input [1,1,0] (paper Fig. 14)"
set xlabel "cycle"; set ylabel "n·(x − p_0) [µm]"
set title "offset along the normal"
set yrange [-1:12]
plot "$csv/05_plane_vf.csv" skip 1 using (strcol(1) eq "linear" && strcol(2) eq "on" ? \$3 : 1/0):7 with lines lw 2 title "on, linear", \
     "" skip 1 using (strcol(1) eq "exact" && strcol(2) eq "on" ? \$3 : 1/0):7 with lines lw 1 title "on, exact", \
     "" skip 1 using (strcol(1) eq "nonlinear" && strcol(2) eq "below" ? \$3 : 1/0):7 with lines dt 3 lw 2 title "below, nonlinear", \
     10 with lines dt 2 lc rgb "black" title "ε"
set autoscale y
set title "travel along the in-plane part of the input"
set ylabel "[mm]"
plot "$csv/05_plane_vf.csv" skip 1 using (strcol(1) eq "linear" && strcol(2) eq "on" ? \$3 : 1/0):8 with lines lw 2 title "linear", \
     "" skip 1 using (strcol(1) eq "nonlinear" && strcol(2) eq "on" ? \$3 : 1/0):8 with lines dt 3 lw 2 title "nonlinear"
unset multiplot
EOF

# 06 — sphere VF on the surface.
gnuplot <<EOF
$common
set output "$out/06_sphere_vf.png"
set multiplot layout 1,2 title "06 sphere VF on the surface (ε_6 = 0), retinal robot, R = 12 mm, ε = 10 µm (paper Fig. 15)"
set xlabel "cycle"; set ylabel "‖x − c‖ − R [µm]"
set title "distance from the surface"
set yrange [-12:12]
plot "$csv/06_sphere_vf.csv" skip 1 using (strcol(1) eq "linear" ? \$2 : 1/0):6 with lines lw 2 title "linear (tangent band)", \
     "" skip 1 using (strcol(1) eq "exact" ? \$2 : 1/0):6 with lines lw 1 title "exact", \
     "" skip 1 using (strcol(1) eq "nonlinear" ? \$2 : 1/0):6 with lines dt 3 lw 2 title "nonlinear", \
     10 with lines dt 2 lc rgb "black" title "±ε", -10 with lines dt 2 lc rgb "black" notitle
set autoscale y
set title "tip path in the x–z plane (exact) on the sphere"
set size ratio -1
set xlabel "x − x_0 [mm]"; set ylabel "z − z_0 [mm]"
set parametric
set trange [-0.8:0.1]
plot "$csv/06_sphere_vf.csv" skip 1 using (strcol(1) eq "exact" ? \$3 : 1/0):5 with lines lw 3 title "tip", \
     12*sin(-t), 12 - 12*cos(t) dt 2 lc rgb "black" title "sphere"
unset multiplot
EOF

# 07 — RCM cone VF.
gnuplot <<EOF
$common
set output "$out/07_rcm_vf.png"
set multiplot layout 1,2 title "07 RCM VF: tip at the apex (ε = 1 µm), axis on the cone (δ = 1e-3 rad) (paper Fig. 16)"
set xlabel "cycle"; set ylabel "tip distance from the apex [µm]"
set title "retinal robot, γ = 15°, quarter sweep at 0.2 rad/s"
set yrange [0:1.2]
plot "$csv/07_rcm_vf.csv" skip 1 using (strcol(1) eq "retinal" && strcol(2) eq "linear" ? \$3 : 1/0):7 with lines lw 2 title "linear", \
     "" skip 1 using (strcol(1) eq "retinal" && strcol(2) eq "exact" ? \$3 : 1/0):7 with lines lw 1 title "exact", \
     "" skip 1 using (strcol(1) eq "retinal" && strcol(2) eq "nonlinear" ? \$3 : 1/0):7 with lines dt 3 lw 2 title "nonlinear", \
     1 with lines dt 2 lc rgb "black" title "ε"
set autoscale y
set title "Cartesian tool, γ = 30°, 2° per cycle: the axis sweeps the cone"
set size ratio -1
set xlabel "axis x"; set ylabel "axis y"
plot "$csv/07_rcm_vf.csv" skip 1 using (strcol(1) eq "cartesian" && strcol(2) eq "exact" ? \$4 : 1/0):5 with linespoints pt 7 ps 0.4 title "axis (exact)"
unset multiplot
EOF

echo "figures written to $out"
