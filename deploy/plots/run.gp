# Figures of one training run: gnuplot -e "run='DIR'; task='guidance'" run.gp
# Reads DIR/metrics.csv and DIR/trajectories.csv; writes DIR/curves.png,
# DIR/trajectories.png and DIR/parameters.png.
if (!exists("run")) run = "."
if (!exists("task")) task = "guidance"
set datafile separator ","
tname = (task eq "turn_round" ? "turn round" : task)
metrics = run."/metrics.csv"
traj = run."/trajectories.csv"
set terminal pngcairo size 1400,900 font "DejaVu Sans,11"

# --- training curves (paper Figs. 7-9 / 14-16) ---
set output run."/curves.png"
set multiplot layout 3,1 title "airdrop training, ".tname
set key off
set grid
set xlabel "episode"
set ylabel "critic loss"
set logscale y
plot metrics using 1:($9 > 0 ? $9 : 1/0) every ::1 with points pt 7 ps 0.2 lc rgb "#4477aa"
unset logscale y
set ylabel "win rate (last 100)"
set yrange [0:1.05]
plot metrics using 1:11 every ::1 with lines lw 2 lc rgb "#228833"
set autoscale y
set ylabel "episode reward"
plot metrics using 1:6 every ::1 with points pt 7 ps 0.2 lc rgb "#bbbbbb", \
     metrics using 1:12 every ::1 with lines lw 2 lc rgb "#ee6677"
unset multiplot

# --- Monte-Carlo trajectories (paper Figs. 10/12, 17/19) ---
set output run."/trajectories.png"
set multiplot layout 2,4 title "Monte-Carlo test episodes (red: path, green: start, blue: ".(task eq "guidance" || task eq "drop" ? "drop position and 200 m drop radius" : "target area, dashed: line of sight at the end").", arrow: final heading)"
set size ratio -1
unset xlabel
unset ylabel
set xlabel "East z (km)"
set ylabel "North x (km)"
set key off
do for [k=0:7] {
  set title sprintf("episode %d", k)
  # A square window around the path and the target, 1 km margin.
  set autoscale x
  set autoscale y
  stats traj using ($1==k ? $4/1000 : 1/0) every ::1 nooutput name "Z"
  stats traj using ($1==k ? $3/1000 : 1/0) every ::1 nooutput name "X"
  stats traj using ($1==k ? $8/1000 : 1/0) every ::1 nooutput name "TZ"
  stats traj using ($1==k ? $7/1000 : 1/0) every ::1 nooutput name "TX"
  zlo = (Z_min < TZ_min ? Z_min : TZ_min); zhi = (Z_max > TZ_max ? Z_max : TZ_max)
  xlo = (X_min < TX_min ? X_min : TX_min); xhi = (X_max > TX_max ? X_max : TX_max)
  half = ((zhi - zlo) > (xhi - xlo) ? (zhi - zlo) : (xhi - xlo)) / 2 + 1
  set xrange [(zlo + zhi) / 2 - half : (zlo + zhi) / 2 + half]
  set yrange [(xlo + xhi) / 2 - half : (xlo + xhi) / 2 + half]
  plot traj using ($1==k ? $4/1000 : 1/0):($1==k ? $3/1000 : 1/0) every ::1 with lines lw 2 lc rgb "#cc3311", \
       traj using ($1==k && $2==0 ? $4/1000 : 1/0):($1==k && $2==0 ? $3/1000 : 1/0) every ::1 with points pt 7 ps 1.5 lc rgb "#228833", \
       traj using ($1==k && $2==0 ? $8/1000 : 1/0):($1==k && $2==0 ? $7/1000 : 1/0) every ::1 with points pt 7 ps 1.5 lc rgb "#0077bb", \
       traj using ($1==k && $2==0 ? $8/1000 : 1/0):($1==k && $2==0 ? $7/1000 : 1/0):(0.2) every ::1 with circles lc rgb "#0077bb" dt 2, \
       traj using ($1==k && $12==1 ? $4/1000 : 1/0):($1==k && $12==1 ? $3/1000 : 1/0):(sin($5*pi/180)*half*0.3):(cos($5*pi/180)*half*0.3) every ::1 with vectors head filled lw 2 lc rgb "#cc3311", \
       traj using ($1==k && $12==1 ? $4/1000 : 1/0):($1==k && $12==1 ? $3/1000 : 1/0):(($8-$4)/1000):(($7-$3)/1000) every ::1 with vectors nohead dt 3 lc rgb "#0077bb"
}
unset multiplot
set size noratio
set autoscale x
set autoscale y

# --- azimuth, action and reward over the steps (Figs. 11/13, 18/20) ---
set output run."/parameters.png"
set multiplot layout 3,4 title "Monte-Carlo test episodes: azimuth, action and reward over the steps"
set key off
unset title
do for [k=0:3] {
  set title sprintf("episode %d", k)
  set xlabel ""
  set ylabel "azimuth (deg)"
  plot traj using ($1==k ? $2 : 1/0):5 every ::1 with lines lw 2 lc rgb "#cc3311", \
       traj using ($1==k ? $2 : 1/0):13 every ::1 with lines dt 2 lc rgb "#0077bb"
}
do for [k=0:3] {
  unset title
  set ylabel "action N_s/N_y^{max}"
  set yrange [-1.05:1.05]
  plot traj using ($1==k && $2 > 0 ? $2 : 1/0):9 every ::1 with lines lw 2 lc rgb "#228833"
  set autoscale y
}
do for [k=0:3] {
  set xlabel "step"
  set ylabel "reward"
  plot traj using ($1==k && $2 > 0 ? $2 : 1/0):10 every ::1 with lines lw 2 lc rgb "#ee6677"
}
unset multiplot
