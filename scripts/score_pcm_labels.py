#!/usr/bin/env python3
# Usage: scripts/score_pcm_labels.py FOLDER RESULT.json
# FOLDER: a PCM generator folder (../shared/data/multirobot_outliers_pcm/pairwise_consistency_maximization/
#   spoiled/simulation/example_Nrobots); RESULT.json: `cmap bench consensus --input FOLDER --outliers pcm --json`.
# The generator writes each robot pair's true separators first in the lower robot's file and as
# many random ones after (data README); this counts how many of each the result rejected.
import json, sys, os
folder, result = sys.argv[1], sys.argv[2]
robot = lambda k: (k >> 56) - ord('a')
outliers, inliers = set(), set()
for name in sorted(os.listdir(folder)):
    if not name.endswith('.g2o'): continue
    a = int(name.split('.')[0])
    by_other = {}
    for line in open(os.path.join(folder, name)):
        f = line.split()
        if not f or not f[0].startswith('EDGE'): continue
        try: i, j = int(f[1]), int(f[2])
        except ValueError: continue
        if robot(i) == robot(j): continue
        other = robot(j) if robot(i) == a else robot(i)
        if other > a: by_other.setdefault(other, []).append((i, j))
    for lst in by_other.values():
        half = len(lst) // 2
        inliers.update(lst[:half]); outliers.update(lst[half:])
j = json.load(open(result))
rej = set(map(tuple, j['rejected']))
print(f"{len(outliers)} outliers: {len(rej & outliers)} rejected ({100*len(rej & outliers)/len(outliers):.1f} %); "
      f"{len(inliers)} inliers: {len(inliers - rej)} kept ({100*len(inliers - rej)/len(inliers):.1f} %); gap {j['relative_gap']:.2e}; "
      f"PCM CPU per pair max {1e3*j['pcm_cpu_seconds_max_pair']:.2f} ms")
