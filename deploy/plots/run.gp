# Figures of one training run: gnuplot -e "run='DIR'; task='guidance'" run.gp
# Reads DIR/metrics.csv and DIR/trajectories.csv; writes DIR/curves.png,
# DIR/trajectories.png and DIR/parameters.png. Drop's trajectory panels also
# show the run-in heading psi_run through the drop position, and any panel
# with wind a wind arrow (where the air moves) with its speed.
if (!exists("run")) run = "."
if (!exists("task")) task = "guidance"
set datafile separator ","
tname = (task eq "turn_round" ? "turn round" : task)
metrics = run."/metrics.csv"
traj = run."/trajectories.csv"
isdrop = (task eq "drop")
# Columns of trajectories.csv (airdrop-eval --trace-csv): 1 episode, 2 step,
# 3 x (north), 4 z (east), 5 psi_deg, ..., 7 target_x, 8 target_z, ...,
# 12 last, 13 psi_los_deg, 14 wind_x, 15 wind_z, 16 psi_run_deg, 17 track_deg
# (14-17 only in traces written since the drop task).
has_wind = system("head -n 1 '".traj."' | grep -q wind_x && echo 1 || echo 0") + 0
# Drop is won on the ground track; the other tasks draw the heading.
final_col = (isdrop && has_wind ? 17 : 5)
any_wind = 0
if (has_wind) {
  stats traj using (abs($14) + abs($15)) every ::1 nooutput name "WALL"
  any_wind = (WALL_max > 0.05)
}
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
set multiplot layout 2,4 title "Monte-Carlo test episodes (red: path, green: start, blue: ".(task eq "guidance" || task eq "drop" ? "drop position and 200 m drop radius" : "target area, dashed: line of sight at the end").", red arrow: final ".(final_col == 17 ? "ground track" : "heading").(isdrop ? ",\ndark blue arrow: run-in heading through the drop position" : "").(any_wind ? ", grey arrow: wind (where the air moves)" : "").")"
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
  zc = (zlo + zhi) / 2; xc = (xlo + xhi) / 2
  unset arrow 1
  unset arrow 2
  if (has_wind) {
    # The episode's mean wind (constant without gusts), north x / east z, m/s.
    # (stats before set xrange: it drops the points outside the x range.)
    stats traj using ($1==k ? $14 : 1/0) every ::1 nooutput name "WX"
    stats traj using ($1==k ? $15 : 1/0) every ::1 nooutput name "WZ"
    if (isdrop) {
      stats traj using ($1==k && $2==0 ? $16 : 1/0) every ::1 nooutput name "RUN"
    }
  }
  set xrange [zc - half : zc + half]
  set yrange [xc - half : xc + half]
  if (has_wind) {
    wind = sqrt(WX_mean**2 + WZ_mean**2)
    wtext = "no wind"
    if (wind > 0.05) {
      wfrom = atan2(-WZ_mean, -WX_mean) * 180 / pi
      wtext = sprintf("wind %.1f m/s from %03.0f deg", wind, wfrom < 0 ? wfrom + 360 : wfrom)
      set title sprintf("episode %d\n%s", k, wtext)
      # Near the top-left corner, pointing where the air moves.
      wl = 0.3 * half
      set arrow 1 from zc - 0.75 * half - wl / 2 * WZ_mean / wind, xc + 0.75 * half - wl / 2 * WX_mean / wind \
          rto wl * WZ_mean / wind, wl * WX_mean / wind head filled size screen 0.012,25 lw 3 lc rgb "#666666" front
    }
    if (isdrop) {
      # The run-in heading psi_run (azimuth from north, clockwise), through the drop position.
      rl = 0.25 * half
      set arrow 2 from TZ_min - rl * sin(RUN_mean * pi / 180), TX_min - rl * cos(RUN_mean * pi / 180) \
          rto 2 * rl * sin(RUN_mean * pi / 180), 2 * rl * cos(RUN_mean * pi / 180) head filled size screen 0.012,25 lw 2.5 lc rgb "#004488" back
      set title sprintf("episode %d, run-in %03.0f deg\n%s", k, RUN_mean, wtext)
    }
  }
  plot traj using ($1==k ? $4/1000 : 1/0):($1==k ? $3/1000 : 1/0) every ::1 with lines lw 2 lc rgb "#cc3311", \
       traj using ($1==k && $2==0 ? $4/1000 : 1/0):($1==k && $2==0 ? $3/1000 : 1/0) every ::1 with points pt 7 ps 1.5 lc rgb "#228833", \
       traj using ($1==k && $2==0 ? $8/1000 : 1/0):($1==k && $2==0 ? $7/1000 : 1/0) every ::1 with points pt 7 ps 1.5 lc rgb "#0077bb", \
       traj using ($1==k && $2==0 ? $8/1000 : 1/0):($1==k && $2==0 ? $7/1000 : 1/0):(0.2) every ::1 with circles lc rgb "#0077bb" dt 2, \
       traj using ($1==k && $12==1 ? $4/1000 : 1/0):($1==k && $12==1 ? $3/1000 : 1/0):(sin(column(final_col)*pi/180)*half*0.3):(cos(column(final_col)*pi/180)*half*0.3) every ::1 with vectors head filled lw 2 lc rgb "#cc3311", \
       traj using ($1==k && $12==1 ? $4/1000 : 1/0):($1==k && $12==1 ? $3/1000 : 1/0):(($8-$4)/1000):(($7-$3)/1000) every ::1 with vectors nohead dt 3 lc rgb "#0077bb"
}
unset multiplot
unset arrow 1
unset arrow 2
set size noratio
set autoscale x
set autoscale y

# --- azimuth, action and reward over the steps (Figs. 11/13, 18/20) ---
set output run."/parameters.png"
set multiplot layout 3,4 title "Monte-Carlo test episodes: azimuth (red: heading, blue dashed: line of sight".(isdrop && has_wind ? ", orange: ground track, dark blue dotted: run-in heading" : "")."), action and reward over the steps"
set key off
unset title
do for [k=0:3] {
  set title sprintf("episode %d", k)
  set xlabel ""
  set ylabel "azimuth (deg)"
  if (isdrop && has_wind) {
    plot traj using ($1==k ? $2 : 1/0):5 every ::1 with lines lw 2 lc rgb "#cc3311", \
         traj using ($1==k ? $2 : 1/0):17 every ::1 with lines lw 1 lc rgb "#ee7733", \
         traj using ($1==k ? $2 : 1/0):13 every ::1 with lines dt 2 lc rgb "#0077bb", \
         traj using ($1==k ? $2 : 1/0):16 every ::1 with lines dt 3 lw 2 lc rgb "#004488"
  } else {
    plot traj using ($1==k ? $2 : 1/0):5 every ::1 with lines lw 2 lc rgb "#cc3311", \
         traj using ($1==k ? $2 : 1/0):13 every ::1 with lines dt 2 lc rgb "#0077bb"
  }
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
