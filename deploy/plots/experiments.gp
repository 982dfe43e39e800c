# Figures of deploy/experiments.sh: gnuplot -e "dir='DIR'" experiments.gp
# Reads the DIR/plot_*.dat of deploy/experiments_summary.py; a figure whose
# data the parts run did not produce is not drawn.
if (!exists("dir")) dir = "runs/experiments"
# 1 if FILE has a data line (not a comment, not blank), else 0.
has_data(file) = system("grep -q '^[^#]' '".file."' 2>/dev/null && echo 1 || echo 0") + 0
set terminal pngcairo size 1400,1000 font "DejaVu Sans,11" noenhanced
set grid
do for [task in "turn_round guidance"] {
  f = dir."/plot_curves_".task.".dat"
  if (has_data(f)) {
  set output dir."/compare_".task.".png"
  set multiplot layout 3,2 title "UER-DDPG vs PER-DDPG, ".task." (win rate and reward: mean over seeds; loss: seed 1)"
  set xlabel "episode"
  set key top right
  set logscale y
  set ylabel "critic loss"
  set title "UER"
  plot f using 1:4 with points pt 7 ps 0.2 lc rgb "#4477aa" notitle
  set title "PER"
  plot f using 1:7 with points pt 7 ps 0.2 lc rgb "#cc3311" notitle
  unset logscale y
  set title ""
  set ylabel "win rate (last 100 episodes)"
  set yrange [0:1.05]
  plot f using 1:2 with lines lw 2 lc rgb "#4477aa" title "UER", f using 1:5 with lines lw 2 lc rgb "#cc3311" title "PER"
  plot f using 1:5 with lines lw 2 lc rgb "#cc3311" title "PER", f using 1:2 with lines lw 2 lc rgb "#4477aa" title "UER"
  set autoscale y
  set ylabel "episode reward (last 100)"
  plot f using 1:3 with lines lw 2 lc rgb "#4477aa" title "UER", f using 1:6 with lines lw 2 lc rgb "#cc3311" title "PER"
  plot f using 1:6 with lines lw 2 lc rgb "#cc3311" title "PER", f using 1:3 with lines lw 2 lc rgb "#4477aa" title "UER"
  unset multiplot
  }

  a = dir."/plot_actors_".task.".dat"
  c = dir."/plot_actor_curves_".task.".dat"
  if (has_data(a) && has_data(c)) {
  set output dir."/actors_".task.".png"
  set terminal pngcairo size 1400,900 font "DejaVu Sans,11" noenhanced
  set multiplot layout 2,2 title "PER-DDPG, ".task.", by actor count: validation win rate during training (seed 1) and final MC win rate (all seeds)"
  set key bottom right
  set ylabel "validation win rate"
  set yrange [0:1.02]
  set xlabel "wall seconds"
  plot for [i=0:3] c index i using 2:4 with linespoints pt 7 ps 0.5 lw 2 title word("1 2 4 8", i+1)." actor(s)"
  set xlabel "environment steps"
  plot for [i=0:3] c index i using 3:4 with linespoints pt 7 ps 0.5 lw 2 title word("1 2 4 8", i+1)." actor(s)"
  set ylabel "MC win rate (final policy)"
  set yrange [*:1.0]
  set xlabel "wall seconds"
  plot for [n in "1 2 4 8"] a using ($1==n+0 ? $2 : 1/0):4 with points pt 7 ps 1.5 title n." actor(s)"
  set xlabel "environment steps"
  plot for [n in "1 2 4 8"] a using ($1==n+0 ? $3 : 1/0):4 with points pt 7 ps 1.5 title n." actor(s)"
  unset multiplot
  }
  set terminal pngcairo size 1400,1000 font "DejaVu Sans,11" noenhanced
  set autoscale y
  set autoscale x
  unset xlabel
  unset ylabel
}

# --- drop (spec §6): win rate by wind band, learned against the baselines ---
b = dir."/plot_drop_wind_bands.dat"
if (has_data(b)) {
  set output dir."/drop_wind_bands.png"
  set terminal pngcairo size 1100,650 font "DejaVu Sans,11" noenhanced
  set title "drop: MC win rate by wind band (learned: mean over seeds, error bar: 95 % interval over seeds;\nbaselines: the same evaluation episodes)"
  unset xlabel
  set ylabel "win rate (%)"
  set yrange [0:115]
  set xrange [-0.6:*]
  unset grid
  set grid ytics
  set key outside bottom center horizontal maxcols 3 samplen 2
  set style fill solid 0.85 border -1
  set boxwidth 0.26
  set xtics nomirror
  set bmargin 5
  set errorbars 2
  # -1 in the data: no such result.
  ok(v) = (v < 0 ? 1/0 : 100 * v)
  plot b using ($0 - 0.28):(ok($2)) with boxes lc rgb "#cc3311" title "learned (default configuration)", \
       b using ($0):(ok($5)):xtic(1) with boxes lc rgb "#0077bb" title "Dubins planner", \
       b using ($0 + 0.28):(ok($6)) with boxes lc rgb "#bbbbbb" title "proportional controller", \
       b using ($0 - 0.28):(ok($2)):(ok($3)):(ok($4)) with yerrorbars lc rgb "black" lw 1.5 pt 7 ps 0.6 notitle, \
       b using ($0 - 0.28):(ok($4) + 3):(sprintf("%.1f", 100 * $2)) with labels font ",9" notitle, \
       b using ($0):(ok($5) + 2):(sprintf("%.1f", 100 * $5)) with labels font ",9" notitle, \
       b using ($0 + 0.28):(ok($6) + 2):(sprintf("%.1f", 100 * $6)) with labels font ",9" notitle
}
