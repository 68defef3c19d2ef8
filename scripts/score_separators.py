#!/usr/bin/env python3
"""Scores the separators of a `cmap swarm --out RUN` on a simulated recording against its
ground truth: a separator is false when its two vertices' true positions are more than
--far metres apart (the simulator puts false detections where the robots were over twice
the detector's range apart, and false team matches join keyframes over 40 m apart; true ones
join robots within sight of each other).

Usage: scripts/score_separators.py RUN DATA [--far 35]
Prints one JSON object: per robot pair the separators PCM rejected and the ones kept, each
split into false and true.
"""
import argparse
import bisect
import json
import pathlib


def read_tum(path):
    rows = []
    for line in open(path):
        if line.strip() and not line.startswith('#'):
            rows.append([float(x) for x in line.split()])
    return rows


def vertex_name(key):  # graph/key.h: the robot's letter in the top byte
    return chr(key >> 56) + str(key & ((1 << 56) - 1))


class Truth:
    """True positions of vertices: the vertex's stamp (its line of estimate.tum) read in
    groundtruth.tum."""

    def __init__(self, run, data, robots):
        self.estimate = {r: read_tum(run / n / 'estimate.tum') for r, n in robots.items()}
        self.groundtruth = {r: read_tum(data / n / 'groundtruth.tum') for r, n in robots.items()}
        self.stamps = {r: [row[0] for row in g] for r, g in self.groundtruth.items()}

    def position(self, vertex):
        robot, index = ord(vertex[0]) - ord('a'), int(vertex[1:])
        stamp = self.estimate[robot][index][0]
        i = bisect.bisect_left(self.stamps[robot], stamp - 1e-6)
        return self.groundtruth[robot][i][1:4]

    def apart(self, a, b):
        pa, pb = self.position(a), self.position(b)
        return sum((x - y) ** 2 for x, y in zip(pa, pb)) ** 0.5


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('run', type=pathlib.Path)
    parser.add_argument('data', type=pathlib.Path)
    parser.add_argument('--far', type=float, default=35.0)
    args = parser.parse_args()
    statuses = [json.load(open(p)) for p in sorted(args.run.glob('*/status.json'))]
    robots = {s['robot']: s['name'] for s in statuses}
    truth = Truth(args.run, args.data, robots)
    pairs = {}
    for s in statuses:
        for p in s['outliers']['pairs']:  # both robots of a pair list the same rejections
            pair = '-'.join(robots[r] for r in sorted(p['robots']))
            rejected = [(v['from'], v['to']) for v in p['rejected']]
            pairs[pair] = {'rejected': rejected}
    kept = {}
    for s in statuses:
        state = json.load(open(args.run / s['name'] / 'state.json'))
        for c in state['separators']:
            a, b = vertex_name(c['from']), vertex_name(c['to'])
            ra, rb = ord(a[0]) - ord('a'), ord(b[0]) - ord('a')
            kept.setdefault('-'.join(robots[r] for r in sorted((ra, rb))), set()).add((a, b))
    out = {'far_m': args.far, 'pairs': {}}
    for pair in sorted(set(pairs) | set(kept)):
        rejected = pairs.get(pair, {}).get('rejected', [])
        held = sorted(kept.get(pair, set()))
        false_rejected = sum(truth.apart(a, b) > args.far for a, b in rejected)
        false_kept = sum(truth.apart(a, b) > args.far for a, b in held)
        out['pairs'][pair] = {'rejected': len(rejected), 'rejected_false': false_rejected,
                              'kept': len(held), 'kept_false': false_kept}
    for key in ('rejected', 'rejected_false', 'kept', 'kept_false'):
        out[key] = sum(p[key] for p in out['pairs'].values())
    out['false_team_matches_injected'] = sum(s['outliers'].get('false_team_matches_injected', 0) for s in statuses)
    print(json.dumps(out, indent=1))


if __name__ == '__main__':
    main()
