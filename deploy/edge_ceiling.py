#!/usr/bin/env python3
"""Upper bound on the MC win rate on the evaluation seeds: of the episodes the
proportional controller loses by leaving the airspace, how many start where a
full turn at N_y^max (radius v^2 / (g N_y^max)) in either direction stays
inside the airspace, i.e. could be saved by a policy that knew the edges?
Usage: deploy/edge_ceiling.py [build dir]   (default build/release)"""
import csv, math, os, subprocess, sys, tempfile

build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "build", "release")
L, v, g, ny = 100000.0, 200.0, 9.81, 3.0
R = v * v / (g * ny)
for task in ["turn_round", "guidance"]:
    with tempfile.NamedTemporaryFile(suffix=".csv") as f:
        subprocess.run([os.path.join(build, "learner", "airdrop-eval"), "--baseline", "proportional", "--task", task,
                        "--traces", "1000", "--trace-csv", f.name], check=True, stdout=subprocess.DEVNULL)
        starts = [r for r in csv.DictReader(open(f.name)) if r["step"] == "0"]
    lost = [r for r in starts if r["outcome"] == "2"]
    savable = 0
    for r in lost:
        x, z, psi = float(r["x"]), float(r["z"]), math.radians(float(r["psi_deg"]))
        for side in (1, -1):
            cx, cz = x + R * math.cos(psi + side * math.pi / 2), z + R * math.sin(psi + side * math.pi / 2)
            if R <= cx <= L - R and R <= cz <= L - R:
                savable += 1
                break
    wins = sum(r["outcome"] == "1" for r in starts)
    print(f"{task}: proportional controller {wins}/1000; {len(lost)} leave the airspace, of which {savable} "
          f"could turn inside it; ceiling about {(wins + savable) / 10:.1f} %")
