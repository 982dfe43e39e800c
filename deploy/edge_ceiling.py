#!/usr/bin/env python3
"""Upper bound on the Monte-Carlo win rate of any policy, from the geometry of
the airspace (spec §1-2).

A start is *doomed* when every control sequence leaves the airspace: even the
tightest escape, a turn at N_y^max (radius v^2 / (g N_y^max)) in either
direction until the heading points away from every edge within reach, crosses
the boundary at a step's end (where the model checks it). No policy can win a
doomed guidance episode (the drop position is at least 5 km away), and only a
turn-round episode that wins within its few steps before the edge could.

Two numbers per task:
  1. on the evaluation seeds: of the episodes the proportional controller
     loses, how many are not doomed (a policy that knew the edges could save
     them), so the ceiling is wins + those;
  2. the expected ceiling over spec §2's uniform starts: 1 - P(doomed), from
     --samples random starts (position and heading uniform).

Usage: deploy/edge_ceiling.py [--build DIR] [--samples N]
       (defaults: build/release, 400000)"""
import argparse, csv, math, os, random, subprocess, tempfile

L, V, G, NY, T = 100000.0, 200.0, 9.81, 3.0, 0.5
R = V * V / (G * NY)  # minimum turn radius, m
REACH = 3.0 * R       # an edge farther than this cannot be hit while turning away


def propagate(x, z, psi, a):
    """Exact arc over one step at overload a * NY (as common/sim/dynamics.cc)."""
    half = 0.5 * G * a * NY / V * T
    sinc = 1.0 - half * half / 6.0 if abs(half) < 1e-6 else math.sin(half) / half
    chord, mean = V * T * sinc, psi + half
    return x + chord * math.cos(mean), z + chord * math.sin(mean), psi + 2.0 * half


def heading_safe(x, z, psi):
    """The velocity has no component towards any edge within REACH."""
    vx, vz = math.cos(psi), math.sin(psi)
    return not ((x > L - REACH and vx > 0) or (x < REACH and vx < 0) or
                (z > L - REACH and vz > 0) or (z < REACH and vz < 0))


def doomed(x, z, psi):
    if min(x, z, L - x, L - z) > REACH:
        return False
    for side in (1.0, -1.0):
        px, pz, pp = x, z, psi
        for _ in range(200):  # a full circle takes 86 steps
            if heading_safe(px, pz, pp):
                return False
            px, pz, pp = propagate(px, pz, pp, side)
            if not (0.0 <= px <= L and 0.0 <= pz <= L):
                break
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "release"))
    ap.add_argument("--samples", type=int, default=400000)
    args = ap.parse_args()
    for task in ["turn_round", "guidance"]:
        with tempfile.NamedTemporaryFile(suffix=".csv") as f:
            subprocess.run([os.path.join(args.build, "learner", "airdrop-eval"), "--baseline", "proportional",
                            "--task", task, "--traces", "1000", "--trace-csv", f.name], check=True,
                           stdout=subprocess.DEVNULL)
            with open(f.name) as fh:
                starts = [r for r in csv.DictReader(fh) if r["step"] == "0"]
        lost = [r for r in starts if r["outcome"] != "1"]
        savable = sum(not doomed(float(r["x"]), float(r["z"]), math.radians(float(r["psi_deg"]))) for r in lost)
        wins = sum(r["outcome"] == "1" for r in starts)
        print(f"{task}: proportional controller {wins}/{len(starts)}; of its {len(lost)} losses {savable} are "
              f"not doomed; ceiling on the evaluation seeds {(wins + savable) / len(starts) * 100:.1f} %")
    rng = random.Random(1)
    n = args.samples
    k = sum(doomed(rng.uniform(0, L), rng.uniform(0, L), rng.uniform(0, 2 * math.pi)) for _ in range(n))
    p = k / n
    se = math.sqrt(p * (1 - p) / n)
    print(f"uniform starts: {100 * p:.2f} % +- {196 * se:.2f} (95 %) are doomed, so the expected ceiling of any "
          f"policy is {100 * (1 - p):.2f} % (guidance; turn round can win a few of them before the edge)")


if __name__ == "__main__":
    main()
