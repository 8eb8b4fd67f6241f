#!/usr/bin/env python3
"""Trains the small range-image segmentation network of examples/onnx_segmenter on simulator
sequences (sage_icp_sim output, KITTI/SemanticKITTI layout) and exports it to ONNX with the
config file the C++ OnnxSegmenter reads.

    train.py --train DIR [DIR...] [--val DIR...] --out MODEL_DIR [--steps 3000] [--width 2048]

The projection below is the one of range_projection.hpp, line for line (RangeNet++'s spherical
projection: the nearest point owns its pixel); if you change one, change the other.
Deterministic for a given thread count (seeded torch and numpy generators).
"""
import argparse
import os
import sys
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

# Class index -> SemanticKITTI id (the network's outputs). Moving ids fold onto their static
# class (a single scan cannot tell), lane-marking is road as in SemanticKITTI's learning map.
CLASS_IDS = [10, 18, 20, 40, 44, 48, 49, 50, 51, 52, 70, 71, 72, 80, 81, 99]
CLASS_NAMES = ["car", "truck", "other-vehicle", "road", "parking", "sidewalk", "other-ground",
               "building", "fence", "other-structure", "vegetation", "trunk", "terrain", "pole",
               "traffic-sign", "other-object"]
# The classes SAGE-ICP's modules rely on that a scan shows little of (a few % of the points).
RARE_CLASSES = ["car", "truck", "other-vehicle", "trunk", "pole", "traffic-sign", "other-object",
                "other-structure"]
EXTRA_MAP = {60: 40, 252: 10, 258: 18, 259: 20, 13: 20, 16: 20, 256: 20, 257: 20}
FOV_UP, FOV_DOWN = 3.0, -25.0


def learning_map():
    """SemanticKITTI id -> class index (-1: ignored in the loss and the mIoU)."""
    lut = np.full(65536, -1, np.int64)
    for k, sid in enumerate(CLASS_IDS):
        lut[sid] = k
    for sid, target in EXTRA_MAP.items():
        lut[sid] = CLASS_IDS.index(target)
    return lut


def project(points, height, width):
    """Returns (u, v, owner image) as range_projection.hpp: owner[v, u] = index of the nearest
    point of the pixel (smallest index on ties), -1 when empty."""
    p = points[:, :3].astype(np.float64)
    r = np.sqrt((p * p).sum(1))
    ok = np.isfinite(r) & (r > 1e-3)
    up, down = np.radians(FOV_UP), np.radians(FOV_DOWN)
    fov = up - down
    with np.errstate(invalid="ignore", divide="ignore"):
        pitch = np.arcsin(np.clip(p[:, 2] / np.where(ok, r, 1.0), -1.0, 1.0))
        yaw = np.arctan2(p[:, 1], p[:, 0])
    u = np.clip(np.floor(0.5 * (1.0 - yaw / np.pi) * width), 0, width - 1).astype(np.int64)
    v = np.clip(np.floor((1.0 - (pitch - down) / fov) * height), 0, height - 1).astype(np.int64)
    idx = np.nonzero(ok)[0]
    # Far first, and among equal ranges the larger index first: the last write wins.
    order = idx[np.lexsort((-idx, -r[idx]))]
    owner = np.full(height * width, -1, np.int64)
    owner[v[order] * width + u[order]] = order
    return u, v, owner.reshape(height, width), r


def frame_tensors(points, labels, height, width, lut):
    """5 x H x W raw channels (range, x, y, z, remission; 0 where empty) and H x W class ids."""
    _, _, owner, r = project(points, height, width)
    has = owner >= 0
    o = owner[has]
    img = np.zeros((5, height, width), np.float32)
    img[0][has] = r[o]
    for c in range(3):
        img[1 + c][has] = points[o, c]
    img[4][has] = points[o, 3]
    lab = np.full((height, width), -1, np.int64)
    if labels is not None:
        lab[has] = lut[labels[o] & 0xFFFF]
    return img, lab, has


def load_sequence(seq, step, height, width, lut, start=0):
    files = sorted(os.listdir(os.path.join(seq, "velodyne")))[start::step]
    imgs, labs = [], []
    for f in files:
        pts = np.fromfile(os.path.join(seq, "velodyne", f), np.float32).reshape(-1, 4)
        lab = np.fromfile(os.path.join(seq, "labels", f[:-4] + ".label"), np.uint32)
        img, l, _ = frame_tensors(pts, lab, height, width, lut)
        imgs.append(img.astype(np.float16))
        labs.append(l.astype(np.int8))
    return imgs, labs


def block(cin, cout, stride=1, dil=1):
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride, padding=dil, dilation=dil, bias=False),
                         nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


class Upsample(nn.Module):
    """x2 up: a 1 x 1 convolution at the coarse level, then bilinear interpolation, which OpenCV
    4.6 runs faster than a 2 x 2 transposed convolution (bench/RESULTS.md, issue 19)."""

    def __init__(self, cin, cout):
        super().__init__()
        self.conv = nn.Conv2d(cin, cout, 1)

    def forward(self, x):
        return F.interpolate(self.conv(x), scale_factor=2, mode="bilinear", align_corners=False)


class RangeSegNet(nn.Module):
    """A small encoder-decoder in SalsaNext's shape, sized for a 64 x 2048 scan on a 2-core CPU
    (inference <= 25 ms, issue 19). The stem folds each 4 neighbouring columns into one pixel
    (a (1, 4) convolution with stride 4: nothing is thrown away, unlike projecting onto fewer
    columns, which hides thin poles behind their neighbours); two levels at 1/2 and 1/4 of that
    with dilated convolutions give context; upsampling with added skips comes back, and a 1 x 1
    head at the full 2048 columns sees the raw channels again beside `c_full` features per column
    (a (1, 4) transposed convolution unfolds them). The full-resolution part is the costly one, so
    c_full is half the stem's width (bench/RESULTS.md, issue 19).
    Only ops that OpenCV 4.6's ONNX importer handles (Conv, BatchNormalization, Relu,
    ConvTranspose, Resize, Add, Concat)."""

    def __init__(self, n_classes, c=(16, 32, 64), fold=4, c_full=8):
        super().__init__()
        self.stem = nn.Sequential(
            nn.Conv2d(5, c[0], (1, fold), (1, fold), bias=False), nn.BatchNorm2d(c[0]),
            nn.ReLU(inplace=True), block(c[0], c[0]))
        self.enc1 = nn.Sequential(block(c[0], c[1], stride=2), block(c[1], c[1], dil=2))
        self.enc2 = nn.Sequential(block(c[1], c[2], stride=2), block(c[2], c[2], dil=2),
                                  block(c[2], c[2], dil=4))
        self.up2 = Upsample(c[2], c[1])
        self.dec1 = block(c[1], c[1])
        self.up1 = Upsample(c[1], c[0])
        self.dec0 = block(c[0], c[0])
        self.up_full = nn.ConvTranspose2d(c[0], c_full, (1, fold), (1, fold))
        self.head = nn.Sequential(nn.Conv2d(c_full + 5, c[0], 1, bias=False),
                                  nn.BatchNorm2d(c[0]), nn.ReLU(inplace=True),
                                  nn.Conv2d(c[0], n_classes, 1))

    def forward(self, x):
        s0 = self.stem(x)
        s1 = self.enc1(s0)
        d1 = self.dec1(self.up2(self.enc2(s1)) + s1)
        d0 = self.dec0(self.up1(d1) + s0)
        return self.head(torch.cat([self.up_full(d0), x], 1))


def normalise(batch, mean, std):
    mask = (batch[:, :1] > 0).float()
    return (batch - mean[None, :, None, None]) / std[None, :, None, None] * mask


def confusion(pred, gt, n):
    keep = gt >= 0
    return np.bincount(n * gt[keep] + pred[keep], minlength=n * n).reshape(n, n)


def iou_report(conf):
    inter = np.diag(conf).astype(np.float64)
    union = conf.sum(0) + conf.sum(1) - inter
    ious = {CLASS_NAMES[k]: inter[k] / union[k] for k in range(len(CLASS_IDS)) if union[k] > 0}
    return ious, float(np.mean(list(ious.values())))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--train", nargs="+", required=True)
    ap.add_argument("--val", nargs="*", default=[])
    ap.add_argument("--out", required=True)
    ap.add_argument("--height", type=int, default=64)
    ap.add_argument("--width", type=int, default=2048, help="columns (the scan's own: 2048)")
    ap.add_argument("--crop", type=int, default=512, help="training crop width (columns)")
    ap.add_argument("--step", type=int, default=2, help="use every step-th training frame")
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--steps", type=int, default=3000, help="optimiser steps (cosine decay)")
    ap.add_argument("--rare-crops", type=float, default=0.5,
                    help="share of crops centred on a pixel of a rare class (RARE_CLASSES)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    torch.manual_seed(a.seed)
    torch.set_num_threads(a.threads)
    rng = np.random.default_rng(a.seed)
    lut = learning_map()
    n_cls = len(CLASS_IDS)

    t0 = time.time()
    imgs, labs = [], []
    for seq in a.train:
        i, l = load_sequence(seq, a.step, a.height, a.width, lut)
        imgs += i
        labs += l
    X = torch.from_numpy(np.stack(imgs))
    Y = torch.from_numpy(np.stack(labs).astype(np.int64))
    print(f"{len(X)} training frames loaded in {time.time() - t0:.0f} s", flush=True)

    valid = X[:, 0] > 0
    mean = torch.stack([X[:, c][valid].float().mean() for c in range(5)])
    std = torch.stack([X[:, c][valid].float().std() for c in range(5)])
    counts = np.bincount(Y[Y >= 0].numpy(), minlength=n_cls).astype(np.float64)
    # Inverse square-root frequency weights (capped) so poles and signs are not ignored.
    w = 1.0 / np.sqrt(np.maximum(counts / counts.sum(), 1e-5))
    weight = torch.tensor(np.minimum(w / w.min(), 50.0), dtype=torch.float32)
    print("class frequency:", dict(zip(CLASS_NAMES, np.round(counts / counts.sum(), 4))))
    # The columns of each frame that show a rare class: half the crops are centred on one, so
    # that a batch sees poles, signs, trunks and vehicles in every step, not once in a while.
    rare = torch.tensor([CLASS_NAMES.index(n) for n in RARE_CLASSES])
    rare_columns = [torch.nonzero(torch.isin(y, rare).any(0)).flatten().numpy() for y in Y]

    net = RangeSegNet(n_cls)
    print(f"RangeSegNet: {sum(p.numel() for p in net.parameters())} parameters", flush=True)
    opt = torch.optim.AdamW(net.parameters(), lr=3e-3, weight_decay=1e-4)
    t_train = time.time()
    step, epoch, loss_sum, loss_n = 0, 0, 0.0, 0
    while step < a.steps:
        net.train()
        perm = rng.permutation(len(X))
        for b in range(len(X) // a.batch):
            if step >= a.steps:
                break
            for g in opt.param_groups:  # cosine decay over the steps
                g["lr"] = 3e-3 * 0.5 * (1 + np.cos(np.pi * step / a.steps)) + 1e-5
            ids = perm[b * a.batch:(b + 1) * a.batch]
            xs, ys = [], []
            for i in ids:
                cols = rare_columns[i]
                if len(cols) and rng.random() < a.rare_crops:
                    c0 = int(cols[rng.integers(len(cols))]) - a.crop // 2
                else:
                    c0 = int(rng.integers(0, a.width))
                c = (c0 + np.arange(a.crop)) % a.width  # the scan is a ring: crops wrap around
                xs.append(X[i][:, :, c])
                ys.append(Y[i][:, c])
            xb = torch.stack(xs).float()
            yb = torch.stack(ys)
            if rng.random() < 0.5:  # mirror y: the scan seen from the other side
                xb = xb.flip(3)
                xb[:, 2] = -xb[:, 2]
                yb = yb.flip(2)
            xb = xb * (1.0 + 0.1 * (torch.rand(xb.shape[0], 1, 1, 1) - 0.5) * torch.tensor(
                [0, 0, 0, 0, 1.0]).view(1, 5, 1, 1))  # remission gain jitter
            out = net(normalise(xb, mean, std))
            loss = F.cross_entropy(out, yb, weight=weight, ignore_index=-1)
            opt.zero_grad()
            loss.backward()
            opt.step()
            loss_sum += loss.item()
            loss_n += 1
            step += 1
            if step % 100 == 0:
                print(f"step {step} loss {loss_sum / loss_n:.3f} "
                      f"{(time.time() - t_train) / 60:.1f} min", flush=True)
                loss_sum, loss_n = 0.0, 0
        epoch += 1
    train_minutes = (time.time() - t_train) / 60

    net.eval()
    os.makedirs(a.out, exist_ok=True)
    dummy = torch.zeros(1, 5, a.height, a.width)
    torch.onnx.export(net, dummy, os.path.join(a.out, "model.onnx"), opset_version=11,
                      input_names=["input"], output_names=["logits"], do_constant_folding=True)
    with open(os.path.join(a.out, "config.yaml"), "w") as f:
        f.write("# sage_icp OnnxSegmenter config (written by train.py)\n")
        f.write("model: model.onnx\n")
        f.write(f"height: {a.height}\nwidth: {a.width}\n")
        f.write(f"fov_up_deg: {FOV_UP}\nfov_down_deg: {FOV_DOWN}\n")
        f.write("# per-channel normalisation of range x y z remission over valid pixels\n")
        f.write("mean: [" + ", ".join(f"{v:.6f}" for v in mean.tolist()) + "]\n")
        f.write("std: [" + ", ".join(f"{v:.6f}" for v in std.tolist()) + "]\n")
        f.write("# class index -> SemanticKITTI id: " + " ".join(CLASS_NAMES) + "\n")
        f.write("learning_map_inv: [" + ", ".join(map(str, CLASS_IDS)) + "]\n")
        f.write("# SemanticKITTI id -> class index, for evaluation (ids not listed: ignored)\n")
        pairs = [f"{sid}: {k}" for k, sid in enumerate(CLASS_IDS)]
        pairs += [f"{sid}: {CLASS_IDS.index(t)}" for sid, t in sorted(EXTRA_MAP.items())]
        f.write("learning_map: {" + ", ".join(pairs) + "}\n")
        f.write("# back-projection: k nearest (in range) valid pixels of a window x window patch\n")
        f.write("knn_window: 5\nknn_k: 5\nknn_cutoff_m: 1.0\n")
    print(f"trained {step} steps ({epoch} epochs) of batch {a.batch} x {a.crop} columns in "
          f"{train_minutes:.1f} min on {a.threads} threads; {len(X)} frames", flush=True)

    if a.val:
        conf = np.zeros((n_cls, n_cls), np.int64)
        with torch.no_grad():
            for seq in a.val:
                vi, vl = load_sequence(seq, 10, a.height, a.width, lut, start=5)  # frames 5, 15, ...
                for img, lab in zip(vi, vl):
                    x = normalise(torch.from_numpy(img.astype(np.float32))[None], mean, std)
                    pred = net(x).argmax(1)[0].numpy().ravel()
                    conf += confusion(pred, lab.astype(np.int64).ravel(), n_cls)
        ious, miou = iou_report(conf)
        print("validation (pixels) mIoU %.3f" % miou)
        for k, v in ious.items():
            print(f"  {k:16s} {v:.3f}")


if __name__ == "__main__":
    sys.exit(main())
