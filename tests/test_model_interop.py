#!/usr/bin/env python3
"""Interoperability of model.h5 with PyTorch: loads the artifact's weights with h5py into torch.nn.LSTM and
torch.nn.Linear modules, runs the validation sequences of the dataset teacher-forced from a zero state, and
checks that the predictions equal tempo-evaluate offline's (pred.h5) to 1e-5 of each target's range.
Run with Debian's /usr/bin/python3.   usage: test_model_interop.py MODEL DATASET PREDICTIONS"""
import sys

import h5py
import numpy as np
import torch


def load_stack(group, input_size, hidden):
    layers = len([k for k in group if k.startswith("weight_ih_l")])
    lstm = torch.nn.LSTM(input_size, hidden, num_layers=layers, batch_first=True).double()
    lstm.load_state_dict({k: torch.from_numpy(group[k][()]).double() for k in group}, strict=True)
    return lstm


def main(model_file, dataset_file, pred_file):
    with h5py.File(model_file) as m, h5py.File(dataset_file) as d, h5py.File(pred_file) as p:
        assert m.attrs["tempo_kind"] == "model"
        variant, hidden = m.attrs["variant"], int(m.attrs["hidden"])
        tasks = list(m.attrs["tasks"])
        time_first = variant in ("SI-TI", "SI-TL")
        task_first = variant in ("SI-TI", "SL-TI")
        w = m["weights"]
        lower = load_stack(w["lstm"], w["lstm/weight_ih_l0"].shape[1], hidden)
        last = load_stack(w["lstm_last"], w["lstm_last/weight_ih_l0"].shape[1], hidden) if "lstm_last" in w else None
        fc = torch.nn.Linear(hidden, w["fc/weight"].shape[0]).double()
        fc.load_state_dict({"weight": torch.from_numpy(w["fc/weight"][()]), "bias": torch.from_numpy(w["fc/bias"][()])})

        n = m["normalisation"].attrs
        lo, hi = n["range"]
        in_min, in_max, out_min, out_max = n["input_min"], n["input_max"], n["target_min"], n["target_max"]
        t_min, t_max = float(n["time_min_s"]), float(n["time_max_s"])
        span = lambda a, b: np.where(b > a, b - a, 1.0)
        norm = lambda v, a, b: np.where(b > a, lo + (hi - lo) * (v - a) / span(a, b), 0.5 * (lo + hi))
        denorm = lambda v, a, b: np.where(b > a, a + (b - a) * (v - lo) / (hi - lo), a)
        t_norm = lambda t: lo + (hi - lo) * (t - t_min) / (t_max - t_min) if t_max > t_min else 0.5 * (lo + hi)

        s = d["sequences"]
        inputs = s["inputs"][()]
        offsets, lengths, val = s["offset"][()], s["length"][()], s["validation"][()]
        times, task_index = s["time_command_s"][()], s["task_index"][()]
        ps = p["sequences"]
        pred, pred_offsets = ps["predictions"][()], ps["offset"][()]
        checked, worst = 0, 0.0
        for i in np.flatnonzero(val):
            x = torch.from_numpy(norm(inputs[offsets[i]:offsets[i] + lengths[i]], in_min, in_max))[None]
            steps = x.shape[1]
            time = torch.full((1, steps, 1), t_norm(times[i]), dtype=torch.double)
            onehot = torch.zeros((1, steps, len(tasks)), dtype=torch.double)
            onehot[..., task_index[i]] = 1.0
            with torch.no_grad():
                first = [x] + ([time] if time_first else []) + ([onehot] if task_first else [])
                h, _ = lower(torch.cat(first, 2))
                if last is not None:
                    late = [h] + ([] if time_first else [time]) + ([] if task_first else [onehot])
                    h, _ = last(torch.cat(late, 2))
                y = fc(h)[0].numpy()
            ours = denorm(y, out_min, out_max)
            theirs = pred[pred_offsets[checked]:pred_offsets[checked] + steps]
            rel = np.abs(ours - theirs) / span(out_min, out_max)
            worst = max(worst, float(rel.max()))
            checked += 1
        assert checked == len(ps["offset"]), (checked, len(ps["offset"]))
        assert checked > 0
        print(f"{variant}: {checked} validation sequences, worst difference {worst:.2e} of the target range")
        assert worst < 1e-5, worst


if __name__ == "__main__":
    main(*sys.argv[1:4])
