#!/usr/bin/env python3
"""PyTorch CPU peer of `uniplane bench backbone`: the same MNASNet + FPN (host/backbone/mnasnet_fpn.h, PlanarRecon's
MnasMulti) built from torch.nn, timed on the same input size, batch and threads.

Prints one JSON line: {"torch": version, "threads": T, "eval_ms": per batch, "train_ms": per batch, ...}.
eval: batch norms folded into the convs (as the engine's eval path), torch.inference_mode, channels-last.
train: batch statistics, forward + backward of the summed MSE of the three outputs against zeros (the
engine's bench step), no optimizer. Exits 3 with a line on stderr when torch cannot be imported, so the
bench can skip the peer with a reason.
"""
import argparse
import json
import statistics
import sys
import time

try:
    import torch
    import torch.nn as nn
    import torch.nn.functional as F
    from torch.nn.utils.fusion import fuse_conv_bn_eval
except ImportError as e:  # the bench prints this and goes on without the peer
    print(f"torch is not importable ({e}); install python3-torch", file=sys.stderr)
    sys.exit(3)


def round_depth(value, divisor=8, round_up_bias=0.9):
    # torchvision's _round_to_multiple_of
    new = max(divisor, int(value + divisor / 2) // divisor * divisor)
    return new if new >= round_up_bias * value else new + divisor


def conv_bn(cin, cout, k, stride=1, groups=1, relu=True):
    layers = [nn.Conv2d(cin, cout, k, stride, k // 2, groups=groups, bias=False), nn.BatchNorm2d(cout)]
    if relu:
        layers.append(nn.ReLU(inplace=True))
    return layers


class InvertedResidual(nn.Module):
    def __init__(self, cin, cout, k, stride, expansion):
        super().__init__()
        mid = cin * expansion
        self.residual = cin == cout and stride == 1
        self.layers = nn.Sequential(*conv_bn(cin, mid, 1), *conv_bn(mid, mid, k, stride, mid),
                                    *conv_bn(mid, cout, 1, relu=False))

    def forward(self, x):
        y = self.layers(x)
        return x + y if self.residual else y


def stack(cin, cout, k, expansion, repeats=3):
    return nn.Sequential(*[InvertedResidual(cin if b == 0 else cout, cout, k, 2 if b == 0 else 1, expansion)
                           for b in range(repeats)])


class MnasFpn(nn.Module):
    def __init__(self, alpha):
        super().__init__()
        d = [round_depth(v * alpha) for v in (32, 16, 24, 40, 80)]
        self.conv0 = nn.Sequential(*conv_bn(3, d[0], 3, 2), *conv_bn(d[0], d[0], 3, 1, d[0]),
                                   *conv_bn(d[0], d[1], 1, relu=False), stack(d[1], d[2], 3, 3))
        self.conv1 = stack(d[2], d[3], 5, 3)
        self.conv2 = stack(d[3], d[4], 5, 6)
        self.out1 = nn.Conv2d(d[4], d[4], 1, bias=False)
        self.inner1 = nn.Conv2d(d[3], d[4], 1, bias=True)
        self.inner2 = nn.Conv2d(d[2], d[4], 1, bias=True)
        self.out2 = nn.Conv2d(d[4], d[3], 3, padding=1, bias=False)
        self.out3 = nn.Conv2d(d[4], d[2], 3, padding=1, bias=False)

    def forward(self, x):
        c0 = self.conv0(x)
        c1 = self.conv1(c0)
        c2 = self.conv2(c1)
        coarse = self.out1(c2)
        t = F.interpolate(c2, scale_factor=2, mode="nearest") + self.inner1(c1)
        mid = self.out2(t)
        t = F.interpolate(t, scale_factor=2, mode="nearest") + self.inner2(c0)
        return self.out3(t), mid, coarse


def fold_batch_norms(module):
    """Replaces every Conv2d followed by a BatchNorm2d inside a Sequential with the folded conv (eval)."""
    for child in module.children():
        fold_batch_norms(child)
    if isinstance(module, nn.Sequential):
        items = list(module)
        out, i = [], 0
        while i < len(items):
            if i + 1 < len(items) and isinstance(items[i], nn.Conv2d) and isinstance(items[i + 1], nn.BatchNorm2d):
                out.append(fuse_conv_bn_eval(items[i], items[i + 1]))
                i += 2
            else:
                out.append(items[i])
                i += 1
        for j in range(len(module)):
            del module[0]
        for m in out:
            module.append(m)
    return module


def timed(fn, repeats, warmup=2):
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--height", type=int, default=240)
    p.add_argument("--width", type=int, default=320)
    p.add_argument("--alpha", type=float, default=1.0)
    p.add_argument("--batch", type=int, default=1)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--memory-format", choices=["channels_last", "contiguous"], default="channels_last")
    a = p.parse_args()
    if min(a.height, a.width, a.batch, a.threads, a.repeats) < 1 or a.height % 16 or a.width % 16:
        p.error("sizes must be positive multiples of 16; batch, threads, repeats >= 1")
    torch.manual_seed(1)
    torch.set_num_threads(a.threads)
    fmt = torch.channels_last if a.memory_format == "channels_last" else torch.contiguous_format
    x = torch.randn(a.batch, 3, a.height, a.width).contiguous(memory_format=fmt)

    net = MnasFpn(a.alpha).to(memory_format=fmt)
    net.train()
    parameters = sum(t.numel() for t in net.parameters())

    def train_step():
        net.zero_grad(set_to_none=False)
        loss = sum((y * y).mean() for y in net(x))
        loss.backward()

    train_ms = timed(train_step, a.repeats)
    net.eval()
    folded = fold_batch_norms(net)
    with torch.inference_mode():
        eval_ms = timed(lambda: folded(x), a.repeats)
    print(json.dumps({"torch": torch.__version__, "threads": torch.get_num_threads(), "batch": a.batch, "memory_format": a.memory_format,
                      "height": a.height, "width": a.width, "parameters": parameters, "eval_ms": eval_ms, "train_ms": train_ms}))


if __name__ == "__main__":
    main()
