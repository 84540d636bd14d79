#!/usr/bin/python3
"""How much of the GT surface a method's occupied voxels cover, and how many of them lie on it (needs
python3-numpy).

usage: tools/eval/occupancy_near_gt.py PRED_ROOT GT_ROOT [CELL_M]

PRED_ROOT/<scene>/voxels.ply: the occupied finest voxels (as `uniplane baseline neuralrecon-ransac` writes);
GT_ROOT/<scene>/planes_mesh.ply: the GT mesh. Both are binned into cells of CELL_M (default 0.08 m, the
bundled model's voxel): recall is the share of GT vertices with a voxel in their cell or a neighbouring one,
precision the share of voxels with a GT vertex so near."""
import os
import sys

import numpy as np

TYPES = {'float': 'f4', 'double': 'f8', 'uchar': 'u1', 'char': 'i1', 'int': 'i4', 'uint': 'u4', 'short': 'i2',
         'ushort': 'u2'}


def vertices(path):
    with open(path, 'rb') as f:
        if f.readline().strip() != b'ply':
            sys.exit('%s: not a PLY file' % path)
        props, count, element = [], 0, None
        while True:
            words = f.readline().decode('ascii').split()
            if not words:
                sys.exit('%s: the header ends early' % path)
            if words[0] == 'format' and words[1] != 'binary_little_endian':
                sys.exit('%s: only binary_little_endian PLY is read' % path)
            if words[0] == 'element':
                element = words[1]
                if element == 'vertex':
                    count = int(words[2])
            elif words[0] == 'property' and element == 'vertex':
                props.append((words[2], TYPES[words[1]]))
            elif words[0] == 'end_header':
                break
        a = np.frombuffer(f.read(count * np.dtype(props).itemsize), dtype=props, count=count)
    return np.stack([a['x'], a['y'], a['z']], 1).astype(np.float64)


def share_near(points, others, cell):
    if len(points) == 0:
        return 0.0
    keys = set(map(tuple, np.floor(others / cell).astype(np.int64)))
    base = np.floor(points / cell).astype(np.int64)
    hit = np.zeros(len(points), bool)
    for d in np.array(np.meshgrid([-1, 0, 1], [-1, 0, 1], [-1, 0, 1])).T.reshape(-1, 3):
        hit |= np.fromiter((tuple(k) in keys for k in base + d), bool, len(points))
    return float(hit.mean())


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    pred_root, gt_root = sys.argv[1], sys.argv[2]
    cell = float(sys.argv[3]) if len(sys.argv) == 4 else 0.08
    recalls, precisions = [], []
    for scene in sorted(os.listdir(pred_root)):
        vox = os.path.join(pred_root, scene, 'voxels.ply')
        if not os.path.isfile(vox):
            continue
        v, g = vertices(vox), vertices(os.path.join(gt_root, scene, 'planes_mesh.ply'))
        recalls.append(share_near(g, v, cell))
        precisions.append(share_near(v, g, cell))
        print('%-20s %7d voxels  GT surface covered %.3f  voxels on it %.3f' % (scene, len(v), recalls[-1],
                                                                               precisions[-1]))
    if recalls:
        print('%-20s %7s         GT surface covered %.3f  voxels on it %.3f' % ('mean', '', np.mean(recalls),
                                                                               np.mean(precisions)))


if __name__ == '__main__':
    main()
