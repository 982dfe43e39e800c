#!/usr/bin/env python3
"""Prints the benchmark targets table from deploy/bench.sh's JSON output."""
import json, re, statistics, sys, os

out = sys.argv[1]
def load(name):
    with open(os.path.join(out, name)) as f:
        return json.load(f)["benchmarks"]
rows = {}
for b in load("core_bench.json") + load("replay_bench.json"):
    if b.get("aggregate_name") == "median":
        rows[b["run_name"]] = b
torch = [float(m) for m in re.findall(r"([0-9.]+) us/update", open(os.path.join(out, "torch_ddpg_step.txt")).read())]
torch_us = statistics.median(torch)

def find(name):
    if name in rows:
        return rows[name]
    for k, v in rows.items():
        if k.startswith(name):
            return v
    raise KeyError(name)

def get(name, key):
    return find(name)[key]

def ns(name):  # time per iteration in ns
    v = find(name)
    return v["cpu_time"] * {"ns": 1, "us": 1e3, "ms": 1e6}[v["time_unit"]]

ddpg_us = get("BM_DdpgUpdate/guidance:1/batch:64", "us_per_update")
print("| benchmark | target | measured (median of 5) |")
print("|---|---|---|")
print(f"| UAV step, turn round, 256 envs | <= 100 ns/env step | {get('BM_UavStep/task:0/envs:256', 'ns_per_env_step'):.1f} ns |")
print(f"| UAV step, guidance, 256 envs | <= 100 ns/env step | {get('BM_UavStep/task:1/envs:256', 'ns_per_env_step'):.1f} ns |")
print(f"| actor forward, guidance, batch 1 | <= 1 us/state | {get('BM_ActorForwardGuidance/1', 'ns_per_state'):.0f} ns |")
print(f"| actor forward, guidance, batch 64 | <= 0.3 us/state | {get('BM_ActorForwardGuidance/64', 'ns_per_state'):.0f} ns |")
print(f"| DDPG update, guidance, batch 64 | >= 5x PyTorch | {ddpg_us:.0f} us vs PyTorch {torch_us:.0f} us = **{torch_us / ddpg_us:.1f}x** ({get('BM_DdpgUpdate/guidance:1/batch:64', 'GFLOPS'):.0f} GFLOP/s) |")
for name, label in [("BM_SumTreeSample64", "sum tree 10^6: sample 64"), ("BM_SumTreeUpdate64", "sum tree 10^6: update 64 priorities")]:
    try:
        print(f"| {label} | <= 5 us | {ns(name) / 1e3:.2f} us |")
    except KeyError:
        pass
try:
    print(f"| sum tree 10^6: inserts | >= 5 M/s | {get('BM_SumTreeInsert', 'items_per_second') / 1e6:.1f} M/s |")
except KeyError:
    pass
