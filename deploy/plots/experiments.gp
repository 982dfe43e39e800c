# Figures of deploy/experiments.sh: gnuplot -e "dir='DIR'" experiments.gp
if (!exists("dir")) dir = "runs/experiments"
set terminal pngcairo size 1400,1000 font "DejaVu Sans,11" noenhanced
set grid
do for [task in "turn_round guidance"] {
  f = dir."/plot_curves_".task.".dat"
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

  a = dir."/plot_actors_".task.".dat"
  c = dir."/plot_actor_curves_".task.".dat"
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
  set terminal pngcairo size 1400,1000 font "DejaVu Sans,11" noenhanced
  set autoscale y
}
