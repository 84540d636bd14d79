#!/usr/bin/python3
"""Which GT planes a method's predicted planes stand on (needs python3-numpy).

usage: tools/eval/plane_match.py PRED_ROOT GT_ROOT

For every scene folder in PRED_ROOT with a planes.json, each predicted plane is compared with the GT planes
of GT_ROOT/<scene>/planes.json whose normals lie within 15 degrees of its own (sign-free): it matches the one
its centroid lies nearest to, if that distance is under 0.15 m. Prints the count and area of the predicted
planes by the kind of GT plane matched ('none': no match)."""
import json
import os
import sys

import numpy as np

MAX_DEG, MAX_M = 15.0, 0.15


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    pred_root, gt_root = sys.argv[1], sys.argv[2]
    by_kind, total, matched = {}, 0, 0
    for scene in sorted(os.listdir(pred_root)):
        pred = os.path.join(pred_root, scene, 'planes.json')
        if not os.path.isfile(pred):
            continue
        gt = json.load(open(os.path.join(gt_root, scene, 'planes.json')))['planes']
        for q in json.load(open(pred))['planes']:
            n, c = np.array(q['normal']), np.array(q['centroid'])
            near = [g for g in gt if np.degrees(np.arccos(min(1.0, abs(float(np.dot(n, g['normal'])))))) < MAX_DEG]
            dist = [abs(float(np.dot(g['normal'], c)) + g['offset']) for g in near]
            ok = bool(dist) and min(dist) < MAX_M
            kind = near[int(np.argmin(dist))]['kind'] if ok else 'none'
            count, area = by_kind.get(kind, (0, 0.0))
            by_kind[kind] = (count + 1, area + q['area'])
            total += 1
            matched += ok
    print('%d predicted planes, %d on a GT plane (%g deg, %g m)' % (total, matched, MAX_DEG, MAX_M))
    for kind, (count, area) in sorted(by_kind.items()):
        print('  %-10s %3d planes %7.1f m2' % (kind, count, area))


if __name__ == '__main__':
    main()
