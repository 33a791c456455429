#!/usr/bin/env python3
"""The reference for tempo-train's iteration time: the same training iteration in PyTorch from Python
(Debian's python3-torch): torch.nn.LSTM stacks as the variant says, torch.nn.Linear, masked MSE, torch.optim.Adam,
on batches drawn from the same dataset the same way (random training sequences from their start, padded to
the longest by holding the last sample, or windows of --window steps). Prints JSON with the seconds per
iteration (batch, forward, backward, update). Run with /usr/bin/python3.

usage: bench_train_torch.py DATASET [--iterations N] [--window W] [--batch B] [--layers L] [--hidden H]
                            [--variant V] [--threads T]"""
import argparse
import json
import statistics
import time

import h5py
import numpy as np
import torch


class Model(torch.nn.Module):
    def __init__(self, variant, features, outputs, tasks, layers, hidden):
        super().__init__()
        self.time_first = variant in ("SI-TI", "SI-TL")
        self.task_first = variant in ("SI-TI", "SL-TI")
        first = features + (1 if self.time_first else 0) + (tasks if self.task_first else 0)
        late = (0 if self.time_first else 1) + (0 if self.task_first else tasks)
        self.lstm = torch.nn.LSTM(first, hidden, num_layers=layers - (1 if late else 0), batch_first=True)
        self.lstm_last = torch.nn.LSTM(hidden + late, hidden, batch_first=True) if late else None
        self.fc = torch.nn.Linear(hidden, outputs)

    def forward(self, x, time_cmd, task):
        steps = x.shape[1]
        t = time_cmd[:, None, :].expand(-1, steps, -1)
        k = task[:, None, :].expand(-1, steps, -1)
        h, _ = self.lstm(torch.cat([x] + ([t] if self.time_first else []) + ([k] if self.task_first else []), 2))
        if self.lstm_last is not None:
            h, _ = self.lstm_last(torch.cat([h] + ([] if self.time_first else [t]) + ([] if self.task_first else [k]), 2))
        return self.fc(h)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dataset")
    ap.add_argument("--iterations", type=int, default=5)
    ap.add_argument("--window", type=int, default=0)
    ap.add_argument("--batch", type=int, default=100)
    ap.add_argument("--layers", type=int, default=8)
    ap.add_argument("--hidden", type=int, default=50)
    ap.add_argument("--variant", default="SI-TL")
    ap.add_argument("--threads", type=int, default=0)
    a = ap.parse_args()
    if a.threads > 0:
        torch.set_num_threads(a.threads)
    torch.manual_seed(1)
    rng = np.random.default_rng(1)
    with h5py.File(a.dataset) as f:
        s = f["sequences"]
        n = f["normalisation"].attrs
        lo, hi = n["range"]
        norm = lambda v, mn, mx: np.where(mx > mn, lo + (hi - lo) * (v - mn) / np.where(mx > mn, mx - mn, 1), 0.5 * (lo + hi))
        x_all = norm(s["inputs"][()], n["input_min"], n["input_max"]).astype(np.float32)
        y_all = norm(s["targets"][()], n["target_min"], n["target_max"]).astype(np.float32)
        off, length, val = s["offset"][()], s["length"][()], s["validation"][()]
        t_cmd = s["time_command_s"][()]
        task_index = s["task_index"][()]
        tasks = len(f.attrs["tasks"])
        t_min, t_max = float(n["time_min_s"]), float(n["time_max_s"])
    train = np.flatnonzero(val == 0)
    model = Model(a.variant, x_all.shape[1], y_all.shape[1], tasks, a.layers, a.hidden)
    opt = torch.optim.Adam(model.parameters(), lr=1e-3)
    times = []
    for _ in range(a.iterations + 1):  # the first iteration warms up and is not counted
        t0 = time.perf_counter()
        pick = rng.choice(train, a.batch)
        steps = a.window if a.window > 0 else int(length[pick].max())
        x = np.empty((a.batch, steps, x_all.shape[1]), np.float32)
        y = np.empty((a.batch, steps, y_all.shape[1]), np.float32)
        for b, i in enumerate(pick):
            idx = off[i] + np.minimum(np.arange(steps), length[i] - 1)
            x[b], y[b] = x_all[idx], y_all[idx]
        tc = torch.tensor(lo + (hi - lo) * (t_cmd[pick] - t_min) / (t_max - t_min), dtype=torch.float32)[:, None]
        k = torch.nn.functional.one_hot(torch.tensor(task_index[pick]), tasks).float()
        out = model(torch.from_numpy(x), tc, k)
        loss = torch.mean((out - torch.from_numpy(y)) ** 2)
        opt.zero_grad()
        loss.backward()
        opt.step()
        times.append(time.perf_counter() - t0)
    times = times[1:]
    print(json.dumps({"tool": "PyTorch (Python)", "torch": torch.__version__, "threads": torch.get_num_threads(),
                      "iterations": a.iterations, "window": a.window, "batch": a.batch,
                      "seconds_per_iteration": statistics.mean(times), "median_s": statistics.median(times)}))


if __name__ == "__main__":
    main()
