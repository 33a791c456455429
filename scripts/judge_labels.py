#!/usr/bin/env python3
"""The labelled pen traces that calibrate the letter judge (tests/judge_labels/, docs/judge.md).

usage:
  judge_labels.py collect OUT.h5 KIND=RECORDING.h5 ... [--broken N] [--seed S]
      pen traces of recordings (demonstrations, playbacks, rollouts), each tagged with its KIND, plus N
      deliberately broken traces made from the demonstrations among them; stored compactly (tip in um,
      normal force in mN, 200 Hz) under random ids, so that an id says nothing of where a trace came from
  judge_labels.py render TRACES.h5 OUTDIR [--per-sheet 4]
      one picture per trace as a person looks at it (pen-down strokes numbered in order with arrows, pen-up
      moves faint, the 30 mm box of the letter; below, the pen speed with pen-down shaded), on sheets in a
      random order; OUTDIR/sheets.json says which ids each sheet holds
  judge_labels.py to-recording TRACES.h5 OUT.h5
      the traces as a tempo recording (200 Hz; the robots' channels zero), for `tempo-evaluate judge`
  judge_labels.py merge-labels TRACES.h5 LABELS.json --labelling NAME A.jsonl... --labelling NAME B.jsonl...
      the labellings in one file, each question's final answer the majority of its labels; the agreement
      between labellings (per question, Cohen's kappa); --disputed FILE lists the ties for another look
  judge_labels.py report TRACES.h5 LABELS.json VERDICTS.jsonl [--split calibration|held-out|all] [--by-kind]
      people against the judge: agreement per question and on success, false accepts and rejects
  judge_labels.py calibrate TRACES.h5 LABELS.json [--config record.json] [--binary tempo-evaluate]
      the judge's thresholds fitted on the calibration half (coordinate descent), reported on the held-out
  judge_labels.py ceiling TRACES.h5 LABELS.json VERDICTS.jsonl
      how far agreement with people can go: per split and question, each labeller against the majority of
      the others (leave one out) beside the judge against the same majorities, and the judge on the traces
      whose labels are unanimous on the question and on the others
  judge_labels.py stops TRACES.h5 LABELS.json VERDICTS.jsonl
      another measure of "stopped" tried against the labels: rests at a stroke's ends (inside its first and
      last fraction of arc length, which the judge leaves out) counted when longer than their own time; the
      grid of speed floor, edge fraction and the two times fitted on the calibration half (success agreement,
      a false accept counting twice), the best reported on both halves beside the shipped judge
Run with Debian's /usr/bin/python3 (h5py, numpy, matplotlib)."""
import argparse
import json
import math
import os
import random
import sys

import h5py
import numpy as np

TOOL = "judge_labels.py"
RATE_HZ = 200
CONTACT_N = 0.05  # pen-down above this normal force (the judge's default)
LETTER_CENTER_M = (0.215, 0.0)  # record.json's operator.letter_center_m
QUESTIONS = ("recognisable", "order", "stopped", "success")


def fail(msg):
    sys.exit(f"{TOOL}: {msg}")


# ---- reading recordings -----------------------------------------------------------------------------------


def open_h5(path, tempo_kind):
    """The HDF5 file, or a one-line error naming it when it cannot be read or is of another kind."""
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        fail(f"{path}: cannot open: {e}")
    if f.attrs.get("tempo_kind") != tempo_kind:
        f.close()
        fail(f"{path}: /tempo_kind: expected {tempo_kind}")
    return f


def read_recording_traces(path, kind, only=None):
    """(meta, tip_m [N,3], force_N [N]) per demonstration of a recording (only the groups named in `only`,
    when given), at RATE_HZ."""
    with open_h5(path, "recording") as f:
        rate = int(f.attrs["rate_hz"])
        if rate % RATE_HZ:
            fail(f"{path}: /rate_hz: expected a multiple of {RATE_HZ}, got {rate}")
        step = rate // RATE_HZ
        out = []
        names = sorted(f["data"].keys(), key=lambda s: int(s.split("_")[-1]) if s.split("_")[-1].isdigit() else s)
        if only is not None:
            missing = sorted(set(only) - set(names))
            if missing:
                fail(f"{path}: /data/{missing[0]}: no such group")
            names = [n for n in names if n in only]
        for name in names:
            g = f["data"][name]
            tip = g["replica/pen_tip_m"][::step]
            force = g["replica/contact_force_N"][::step, 2]
            meta = {
                "kind": kind,
                "task": str(g.attrs["task"]),
                "commanded_time_s": float(g.attrs["commanded_time_s"]),
                "source": f"{path}:{name}",
            }
            out.append((meta, tip, force))
        return out


# ---- deliberately broken traces ---------------------------------------------------------------------------


def contact_runs(force, merge_samples=6):
    """[begin, end) sample runs of contact, gaps of up to merge_samples merged."""
    down = force > CONTACT_N
    runs = []
    i, n = 0, len(force)
    while i < n:
        if not down[i]:
            i += 1
            continue
        j = i
        while j < n and down[j]:
            j += 1
        if runs and i - runs[-1][1] <= merge_samples:
            runs[-1][1] = j
        else:
            runs.append([i, j])
        i = j
    return [r for r in runs if r[1] - r[0] >= 10]


def pen_up_move(a, b, lift_m, seconds):
    """A lifted move from tip a to tip b (raised by lift_m in the middle), no force: a minimum-jerk profile
    lasting `seconds` plus 1 s per 100 mm, as a hand moves between strokes."""
    seconds += np.linalg.norm(b - a) / 0.1
    n = max(2, int(seconds * RATE_HZ))
    tau = np.linspace(0.0, 1.0, n)
    s = (10 * tau**3 - 15 * tau**4 + 6 * tau**5)[:, None]
    path = (1 - s) * a + s * b
    path[:, 2] += lift_m * np.sin(np.pi * tau)
    return path, np.zeros(n)


def compose(lead_in, strokes, tail, lift_m=0.006, move_s=0.25):
    """Concatenates the lead-in (tip, force), pen-down strokes (tip, force) joined by lifted moves, the tail."""
    tips, forces = [lead_in[0]], [lead_in[1]]
    last = lead_in[0][-1]
    for k, (tip, force) in enumerate(strokes):
        if k > 0 or np.linalg.norm(tip[0] - last) > 1e-4:
            move, mf = pen_up_move(last, tip[0], lift_m, move_s)
            tips.append(move)
            forces.append(mf)
        tips.append(tip)
        forces.append(force)
        last = tip[-1]
    if tail is not None and len(tail[0]):
        move, mf = pen_up_move(last, tail[0][0], lift_m, move_s)
        tips += [move, tail[0]]
        forces += [mf, tail[1]]
    return np.concatenate(tips), np.concatenate(forces)


def split(tip, force):
    runs = contact_runs(force)
    if not runs:
        return None
    lead = (tip[: runs[0][0]], force[: runs[0][0]])
    strokes = [(tip[b:e].copy(), force[b:e].copy()) for b, e in runs]
    tail = (tip[runs[-1][1] :], force[runs[-1][1] :])
    return lead, strokes, tail


def reverse_stroke(stroke):
    tip, force = stroke
    rev = tip[::-1].copy()
    rev[:, 2] = tip[:, 2]  # the pen's height and force keep their course in time
    return rev, force


def letter_center(tip):
    return 0.5 * (tip[:, :2].min(axis=0) + tip[:, :2].max(axis=0))


def smooth_noise(rng, n, amplitude_m, knots):
    """A smooth random displacement [n, 2] (cubic-ish interpolation of random knots)."""
    xs = np.linspace(0, n - 1, knots)
    out = np.zeros((n, 2))
    for d in range(2):
        ys = rng.normal(0.0, amplitude_m, knots)
        out[:, d] = np.interp(np.arange(n), xs, ys)
    k = max(1, n // (knots * 2))
    kernel = np.ones(k) / k
    for d in range(2):
        out[:, d] = np.convolve(out[:, d], kernel, mode="same")
    return out


def break_trace(rng, tip, force, task, kind):
    """One deliberately broken copy of a demonstration: (tip, force, task, description) or None."""
    parts = split(tip, force)
    if parts is None:
        return None
    lead, strokes, tail = parts
    if kind == "swapped":
        if len(strokes) < 2:
            return None
        order = list(range(len(strokes)))
        while order == sorted(order):
            rng.shuffle(order)
        t, f = compose(lead, [strokes[i] for i in order], tail)
        return t, f, task, f"strokes in order {[i + 1 for i in order]}"
    if kind == "reversed":
        i = int(rng.integers(len(strokes)))
        strokes[i] = reverse_stroke(strokes[i])
        t, f = compose(lead, strokes, tail)
        return t, f, task, f"stroke {i + 1} reversed"
    if kind == "cut":
        fraction = float(rng.uniform(0.2, 0.7))
        tip_l, f_l = strokes[-1]
        keep = max(10, int(len(f_l) * fraction))
        if len(strokes) > 1 and rng.random() < 0.4:
            strokes = strokes[:-1]
            what = "last stroke left out"
        else:
            strokes[-1] = (tip_l[:keep], f_l[:keep])
            what = f"last stroke cut at {fraction:.2f}"
        t, f = compose(lead, strokes, tail)
        return t, f, task, what
    if kind == "stuck":
        hold_s = float(rng.uniform(0.2, 2.0))
        i = int(rng.integers(len(strokes)))
        tip_s, f_s = strokes[i]
        at = int(len(f_s) * rng.uniform(0.3, 0.7))
        n = int(hold_s * RATE_HZ)
        held_tip = np.repeat(tip_s[at : at + 1], n, axis=0)
        held_f = np.full(n, f_s[at]) * (1 + 0.05 * rng.normal(size=n))
        strokes[i] = (np.concatenate([tip_s[:at], held_tip, tip_s[at:]]), np.concatenate([f_s[:at], held_f, f_s[at:]]))
        t, f = compose(lead, strokes, tail)
        return t, f, task, f"stroke {i + 1} stuck {hold_s:.2f} s"
    if kind == "scaled":
        s = float(rng.choice([rng.uniform(0.25, 0.6), rng.uniform(0.7, 1.4), rng.uniform(1.6, 2.6)]))
        c = letter_center(np.concatenate([st[0] for st in strokes]))
        out = tip.copy()
        out[:, :2] = c + s * (tip[:, :2] - c)
        return out, force.copy(), task, f"scaled x{s:.2f}"
    if kind == "sloppy":
        amp_mm = float(rng.uniform(0.5, 6.0))
        out = tip.copy()
        out[:, :2] += smooth_noise(rng, len(tip), amp_mm * 1e-3, knots=int(rng.integers(6, 30)))
        return out, force.copy(), task, f"smooth wobble {amp_mm:.1f} mm"
    if kind == "distorted":
        sx, sy = (float(v) for v in rng.uniform(0.6, 1.5, 2))
        shear = float(rng.uniform(-0.5, 0.5))
        c = letter_center(np.concatenate([st[0] for st in strokes]))
        d = tip[:, :2] - c
        out = tip.copy()
        out[:, 0] = c[0] + sx * d[:, 0] + shear * d[:, 1]
        out[:, 1] = c[1] + sy * d[:, 1]
        return out, force.copy(), task, f"stretched {sx:.2f} x {sy:.2f}, shear {shear:.2f}"
    if kind == "other letter":
        other = str(rng.choice([x for x in "ABC" if x != task]))
        return tip.copy(), force.copy(), other, f"a {task} commanded as {other}"
    raise ValueError(kind)


BROKEN_KINDS = ("swapped", "reversed", "cut", "stuck", "scaled", "sloppy", "distorted", "other letter")


def collect(a):
    traces = []
    for spec in a.recordings:
        if "=" not in spec:
            fail(f"{spec}: expected KIND=RECORDING.h5[::GROUP,GROUP...]")
        kind, path = spec.split("=", 1)
        only = None
        if "::" in path:
            path, groups = path.rsplit("::", 1)
            only = [g for g in groups.split(",") if g]
        traces += read_recording_traces(path, kind, only)
    rng = np.random.default_rng(a.seed)
    demos = [t for t in traces if t[0]["kind"] == "demonstration"]
    if a.broken and not demos:
        fail("--broken needs demonstration=RECORDING.h5 among the inputs")
    made = 0
    while made < a.broken:
        kind = BROKEN_KINDS[made % len(BROKEN_KINDS)]
        meta, tip, force = demos[int(rng.integers(len(demos)))]
        broken = break_trace(rng, tip, force, meta["task"], kind)
        if broken is None:
            continue
        t, f, task, what = broken
        traces.append(({"kind": f"broken: {kind}", "task": task, "commanded_time_s": meta["commanded_time_s"],
                        "source": f"{meta['source']} ({what})"}, t, f))
        made += 1
    # --append keeps every trace of OUT under its id and draws the new ones' ids from those still free.
    kept = read_traces(a.out) if a.append else {}
    free = sorted(set(range(1000, 10000)) - {int(n[1:]) for n in kept})
    if len(traces) > len(free):
        fail(f"{a.out}: room for {len(free)} more trace ids, {len(traces)} asked")
    ids = random.Random(a.seed).sample(free, len(traces))
    tmp = a.out + ".tmp"
    with h5py.File(tmp, "w") as f:
        f.attrs["tempo_kind"] = "judge_traces"
        f.attrs["rate_hz"] = RATE_HZ
        f.attrs["units"] = "tip_um: replica pen tip in the base frame, micrometres; force_mN: normal force"
        g = f.create_group("traces")
        old = [(meta, tip, force, int(n[1:])) for n, (meta, tip, force) in sorted(kept.items())]
        for meta, tip, force, i in old + [(m, t, fo, i) for (m, t, fo), i in zip(traces, ids)]:
            h = g.create_group(f"t{i}")
            for k, v in meta.items():
                h.attrs[k] = v
            h.create_dataset("tip_um", data=np.round(tip * 1e6).astype(np.int32), compression="gzip",
                             compression_opts=9, shuffle=True)
            h.create_dataset("force_mN", data=np.round(np.clip(force, 0, 30) * 1e3).astype(np.int16),
                             compression="gzip", compression_opts=9, shuffle=True)
    os.replace(tmp, a.out)
    kinds = {}
    for meta, _, _ in traces:
        kinds[meta["kind"]] = kinds.get(meta["kind"], 0) + 1
    print(json.dumps({"out": a.out, "kept": len(kept), "traces": len(traces), "kinds": kinds,
                      "new_ids": [f"t{i}" for i in ids]}, indent=2))


# ---- reading the compact traces ---------------------------------------------------------------------------


def read_traces(path):
    with open_h5(path, "judge_traces") as f:
        out = {}
        for name, g in f["traces"].items():
            meta = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in g.attrs.items()}
            meta = {k: (float(v) if isinstance(v, np.floating) else v) for k, v in meta.items()}
            out[name] = (meta, g["tip_um"][:] * 1e-6, g["force_mN"][:] * 1e-3)
        return out


def to_recording(a):
    traces = read_traces(a.traces)
    tmp = a.out + ".tmp"
    with h5py.File(tmp, "w") as f:
        f.attrs["tempo_kind"] = "recording"
        f.attrs["tempo_schema_version"] = np.int64(1)
        f.attrs["tempo_version"] = "judge_labels.py"
        f.attrs["rate_hz"] = np.int64(RATE_HZ)
        f.attrs["joint_names"] = "j1,j2,j3"
        f.attrs["source"] = "import"
        f.attrs["config"] = json.dumps({"tool": TOOL, "traces": a.traces})
        f.attrs["inputs"] = ""
        data = f.create_group("data")
        for name, (meta, tip, force) in sorted(traces.items()):
            g = data.create_group(name)
            n = len(force)
            g.attrs["task"] = meta["task"]
            g.attrs["commanded_time_s"] = float(meta["commanded_time_s"])
            g.attrs["measured_time_s"] = -1.0
            g.attrs["trial"] = np.int64(0)
            g.attrs["seed"] = np.int64(0)
            g.attrs["saturation_ticks"] = np.int64(0)
            g.attrs["contact_lost_ticks"] = np.int64(-1)
            z = dict(compression="gzip", compression_opts=4, shuffle=True)
            g.create_dataset("t_s", data=np.arange(n) / RATE_HZ)
            zero = np.zeros((n, 3))
            for robot in ("primary", "replica"):
                for ds in ("q_rad", "dq_radps", "tau_res_Nm", "tau_ref_Nm"):
                    g.create_dataset(f"{robot}/{ds}", data=zero, **z)
            g.create_dataset("replica/pen_tip_m", data=tip, **z)
            cf = np.zeros((n, 3))
            cf[:, 2] = force
            g.create_dataset("replica/contact_force_N", data=cf, **z)
    os.replace(tmp, a.out)
    if not getattr(a, "quiet", False):
        print(a.out)


# ---- pictures ---------------------------------------------------------------------------------------------


def paper_mm(tip):
    """Paper coordinates in mm about the letter's centre: u to the writer's right, v up the page."""
    return np.stack([-(tip[:, 1] - LETTER_CENTER_M[1]) * 1e3, (tip[:, 0] - LETTER_CENTER_M[0]) * 1e3], axis=1)


def draw_trace(ax_letter, ax_speed, name, meta, tip, force):
    import matplotlib.pyplot as plt

    p = paper_mm(tip)
    t = np.arange(len(force)) / RATE_HZ
    runs = contact_runs(force, merge_samples=6)
    up = force <= CONTACT_N
    pu = p.copy()
    pu[~up] = np.nan
    ax_letter.plot(pu[:, 0], pu[:, 1], color="0.8", lw=0.7, ls=":")
    ax_letter.add_patch(plt.Rectangle((-15, -15), 30, 30, fill=False, ls="--", lw=0.6, ec="0.6"))
    colors = plt.cm.tab10.colors
    numbered = 0
    labels = []  # where the stroke numbers stand, kept apart
    for b, e in runs:
        seg = p[b:e]
        length = np.sum(np.linalg.norm(np.diff(seg, axis=0), axis=1))
        if length < 1.0:
            ax_letter.plot(seg[:, 0], seg[:, 1], ".", color="k", ms=2)
            continue
        numbered += 1
        c = colors[(numbered - 1) % 10]
        ax_letter.plot(seg[:, 0], seg[:, 1], color=c, lw=1.6)
        arc = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(seg, axis=0), axis=1))])
        for frac in (0.3, 0.7):
            k = int(np.searchsorted(arc, frac * arc[-1]))
            k = min(max(k, 1), len(seg) - 2)
            j = min(len(seg) - 1, k + 3)
            if np.linalg.norm(seg[j] - seg[k - 1]) > 1e-6:
                ax_letter.annotate("", xy=seg[j], xytext=seg[k - 1],
                                   arrowprops=dict(arrowstyle="-|>", color=c, lw=1.2, mutation_scale=14))
        # The number stands a little before the stroke's start, against its first direction, away from others.
        k = min(len(seg) - 1, max(1, int(np.searchsorted(arc, min(2.0, 0.2 * arc[-1])))))
        back = seg[0] - seg[k]
        back = back / max(np.linalg.norm(back), 1e-9)
        at = seg[0] + 3.5 * back
        while any(np.linalg.norm(at - q) < 4.5 for q in labels):
            at = at + 4.5 * back
        labels.append(at)
        ax_letter.plot(*seg[0], "o", ms=3, color=c)
        ax_letter.plot(*at, "o", ms=11, mfc="white", mec=c, mew=1.5)
        ax_letter.text(*at, str(numbered), ha="center", va="center", fontsize=8, color=c, weight="bold")
        ax_speed.axvspan(t[b], t[e - 1], color=c, alpha=0.18, lw=0)
        ax_speed.text(0.5 * (t[b] + t[e - 1]), 1.0, str(numbered), transform=ax_speed.get_xaxis_transform(),
                      ha="center", va="bottom", fontsize=7, color=c, weight="bold")
    ax_letter.set_xlim(-35, 35)
    ax_letter.set_ylim(-35, 35)
    ax_letter.set_aspect("equal")
    ax_letter.tick_params(labelsize=6)
    ax_letter.set_title(f"{name}: commanded letter {meta['task']}, {meta['commanded_time_s']:g} s", fontsize=9)
    # Speed in the paper's plane over 20 ms (central difference), mm/s.
    w = 2
    v = np.zeros(len(p))
    if len(p) > 2 * w:
        v[w:-w] = np.linalg.norm(p[2 * w :] - p[: -2 * w], axis=1) / (2 * w / RATE_HZ)
    ax_speed.plot(t, v, color="k", lw=0.7)
    ax_speed.set_xlim(0, t[-1] if len(t) else 1)
    ax_speed.set_ylim(0, max(10.0, np.percentile(v, 99.5) * 1.15))
    ax_speed.set_ylabel("pen speed\nmm/s", fontsize=6)
    ax_speed.set_xlabel("time, s (pen down shaded)", fontsize=6)
    ax_speed.tick_params(labelsize=6)


def render(a):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    traces = read_traces(a.traces)
    names = sorted(traces)
    if a.ids:
        with open(a.ids) as f:
            wanted = set(f.read().split())
        names = [n for n in names if n in wanted]
    random.Random(a.seed).shuffle(names)
    os.makedirs(a.outdir, exist_ok=True)
    sheets = {}
    per = a.per_sheet
    cols = 2
    rows = math.ceil(per / cols)
    for s in range(0, len(names), per):
        chunk = names[s : s + per]
        fig = plt.figure(figsize=(6.2 * cols, 7.0 * rows))
        grid = fig.add_gridspec(rows * 2, cols, height_ratios=[3.2, 1] * rows, hspace=0.35, wspace=0.18)
        for k, name in enumerate(chunk):
            r, c = divmod(k, cols)
            draw_trace(fig.add_subplot(grid[2 * r, c]), fig.add_subplot(grid[2 * r + 1, c]), name, *traces[name])
        sheet = f"sheet_{s // per + 1:03d}.png"
        fig.savefig(os.path.join(a.outdir, sheet), dpi=80, bbox_inches="tight")
        plt.close(fig)
        sheets[sheet] = chunk
    with open(os.path.join(a.outdir, "sheets.json"), "w") as f:
        json.dump(sheets, f, indent=1)
    render_templates(os.path.join(a.outdir, "templates.png"))
    print(json.dumps({"sheets": len(sheets), "traces": len(names), "outdir": a.outdir}))


def render_templates(out):
    """The three letters as the operator writes them (data/letters): strokes numbered, with direction."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    here = os.path.dirname(os.path.abspath(__file__))
    fig, axes = plt.subplots(1, 3, figsize=(10, 3.8))
    for ax, letter in zip(axes, "ABC"):
        with open(os.path.join(here, "..", "data", "letters", f"{letter}.json")) as f:
            spec = json.load(f)
        colors = plt.cm.tab10.colors
        for k, stroke in enumerate(spec["strokes"]):
            pts = [np.array(stroke["start"], float)]
            for seg in stroke["segments"]:
                if "line" in seg:
                    pts += list(np.linspace(pts[-1], np.array(seg["line"], float), 20)[1:])
                else:
                    arc = seg["arc"]
                    ang = np.radians(np.linspace(arc["from_deg"], arc["to_deg"], 60))
                    c = np.array(arc["center"], float)
                    pts += list(c + arc["radius"] * np.stack([np.cos(ang), np.sin(ang)], axis=1))[1:]
            pts = np.array(pts)
            c = colors[k]
            ax.plot(pts[:, 0], pts[:, 1], color=c, lw=2)
            arcl = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
            for frac in (0.3, 0.7):
                i = min(max(int(np.searchsorted(arcl, frac * arcl[-1])), 1), len(pts) - 3)
                ax.annotate("", xy=pts[i + 2], xytext=pts[i - 1],
                            arrowprops=dict(arrowstyle="-|>", color=c, lw=1.5, mutation_scale=16))
            ax.plot(*pts[0], "o", ms=13, mfc="white", mec=c, mew=1.5)
            ax.text(*pts[0], str(k + 1), ha="center", va="center", fontsize=9, color=c, weight="bold")
        ax.add_patch(plt.Rectangle((-15, -15), 30, 30, fill=False, ls="--", lw=0.6, ec="0.6"))
        ax.set_xlim(-25, 25)
        ax.set_ylim(-25, 25)
        ax.set_aspect("equal")
        ax.set_title(f"{letter}: {len(spec['strokes'])} stroke(s)", fontsize=10)
    fig.suptitle("The letters as taught: stroke order (numbers) and direction (arrows); dashed: 30 mm box")
    fig.savefig(out, dpi=80, bbox_inches="tight")
    plt.close(fig)


# ---- people against the judge -----------------------------------------------------------------------------


def split_of(name):
    """The fixed calibration / held-out split: by the trace id's parity (ids are random)."""
    return "calibration" if int(name[1:]) % 2 == 0 else "held-out"


def cohen_kappa(a, b):
    a, b = np.asarray(a, bool), np.asarray(b, bool)
    po = np.mean(a == b)
    pa, pb = a.mean(), b.mean()
    pe = pa * pb + (1 - pa) * (1 - pb)
    return float((po - pe) / (1 - pe)) if pe < 1 else 1.0


def read_label_lines(paths, names):
    out = {}
    for path in paths:
        with open(path) as f:
            for k, line in enumerate(f, 1):
                if not line.strip():
                    continue
                try:
                    row = json.loads(line)
                except json.JSONDecodeError as e:
                    fail(f"{path}: line {k}: not JSON: {e}")
                if row.get("id") not in names:
                    fail(f"{path}: line {k}: id: no such trace: {row.get('id')!r}")
                for q in QUESTIONS:
                    if not isinstance(row.get(q), bool):
                        fail(f"{path}: line {k}: {q}: expected true or false, got {row.get(q)!r}")
                out[row["id"]] = {q: row[q] for q in QUESTIONS} | {"note": str(row.get("note", "")),
                                                                   "by": os.path.basename(path).split(".")[0]}
    return out


def majority(row):
    """Each question's final answer from a trace's labels {labelling: answers}: the majority, None on a tie."""
    final = {}
    for q in QUESTIONS:
        yes = sum(r[q] for r in row.values())
        no = len(row) - yes
        final[q] = True if yes > no else False if no > yes else None
    return final


def between(pi, pj, traces):
    """Two labellings' agreement and Cohen's kappa per question over `traces`."""
    return {q: {"agreement": float(np.mean([pi[t][q] == pj[t][q] for t in traces])),
                "kappa": cohen_kappa([pi[t][q] for t in traces], [pj[t][q] for t in traces])}
            for q in QUESTIONS}


def merge_labels(a):
    """Every labelling in one file. Each question's final answer is the majority of the labels it has; a tie
    is unsettled (and listed by --disputed for another look). Agreement and Cohen's kappa are reported for
    every pair of labellings that cover every trace."""
    names = set(read_traces(a.traces))
    passes = []
    for group in a.labelling:
        name, files = group[0], group[1:]
        if not files:
            fail(f"--labelling {name}: expected a name and at least one JSON-lines file")
        passes.append((name, read_label_lines(files, names)))
    complete = [(n, p) for n, p in passes if set(p) == names]
    if len(complete) < 2:
        fail("expected at least two --labelling of every trace")
    labels, todo = {}, []
    for t in sorted(names):
        row = {n: p[t] for n, p in passes if t in p}
        row["final"] = majority(row)
        if any(v is None for v in row["final"].values()):
            todo.append(t)
        labels[t] = row
    if a.disputed:
        with open(a.disputed, "w") as f:
            f.write("\n".join(todo) + "\n")
    pairs = {}
    for i in range(len(complete)):
        for j in range(i + 1, len(complete)):
            (ni, pi), (nj, pj) = complete[i], complete[j]
            pairs[f"{ni} / {nj}"] = between(pi, pj, sorted(names))
    mean = {q: {k: float(np.mean([p[q][k] for p in pairs.values()])) for k in ("agreement", "kappa")}
            for q in QUESTIONS}
    out = {
        "what": "people's judgements of the pen traces in traces.h5 (tests/judge_labels/README.md): blind "
        "labellings, each trace's final answer per question the majority of its labels",
        "questions": list(QUESTIONS),
        "instructions": "INSTRUCTIONS.md",
        "labellings": {n: len(p) for n, p in passes},
        "between_labellings": pairs,
        "between_labellings_mean": mean,
        "unsettled": len(todo),
        "labels": labels,
    }
    tmp = a.out + ".tmp"
    with open(tmp, "w") as f:
        json.dump(out, f, indent=1, sort_keys=True)
    os.replace(tmp, a.out)
    print(json.dumps({k: out[k] for k in ("labellings", "between_labellings_mean", "unsettled")}, indent=2))


def add_labels(a):
    """Labellings of traces added to traces.h5 (collect --append) merged into an existing labels.json: each
    touched trace's final answers again the majority of all its labels, every trace must end with at least
    two, and the agreement and kappa of every pair of the new labellings over the traces they share."""
    names = set(read_traces(a.traces))
    with open(a.labels) as f:
        out = json.load(f)
    labels = out["labels"]
    passes = []
    for group in a.labelling:
        name, files = group[0], group[1:]
        if not files:
            fail(f"--labelling {name}: expected a name and at least one JSON-lines file")
        if name in out["labellings"]:
            fail(f"--labelling {name}: {a.labels} has a labelling of that name")
        passes.append((name, read_label_lines(files, names)))
    for name, p in passes:
        for t, row in p.items():
            labels.setdefault(t, {})[name] = row
        out["labellings"][name] = len(p)
    short = sorted(t for t in names if len([k for k in labels.get(t, {}) if k != "final"]) < 2)
    if short:
        fail(f"{len(short)} traces have fewer than two labels (e.g. {short[0]})")
    todo = []
    for t in sorted(names):
        labels[t]["final"] = majority({k: v for k, v in labels[t].items() if k != "final"})
        if any(v is None for v in labels[t]["final"].values()):
            todo.append(t)
    for i in range(len(passes)):
        for j in range(i + 1, len(passes)):
            (ni, pi), (nj, pj) = passes[i], passes[j]
            shared = sorted(set(pi) & set(pj))
            if not shared:
                continue
            out["between_labellings"][f"{ni} / {nj}"] = between(pi, pj, shared) | {"traces": len(shared)}
    if a.disputed:
        with open(a.disputed, "w") as f:
            f.write("\n".join(todo) + "\n")
    out["unsettled"] = len(todo)
    tmp = a.labels + ".tmp"
    with open(tmp, "w") as f:
        json.dump(out, f, indent=1, sort_keys=True)
    os.replace(tmp, a.labels)
    print(json.dumps({"labellings": out["labellings"], "unsettled": len(todo)}, indent=2))


def read_verdicts(path):
    with open(path) as f:
        return {v["group"]: v for v in (json.loads(line) for line in f if line.strip())}


JUDGE_ANSWER = {"recognisable": "recognisable", "order": "in_order", "stopped": "stopped", "success": "success"}


def compare(labels, verdicts, split):
    """People (the final labels) against the judge on one split: per question and on success."""
    rows = [n for n in sorted(labels) if split == "all" or split_of(n) == split]
    missing = [n for n in rows if n not in verdicts]
    if missing:
        fail(f"no verdict for {len(missing)} labelled traces, e.g. {missing[0]}")
    out = {"split": split, "traces": len(rows), "questions": {}}
    for q in QUESTIONS:
        people = np.array([labels[n]["final"][q] for n in rows], bool)
        judge = np.array([verdicts[n][JUDGE_ANSWER[q]] for n in rows], bool)
        out["questions"][q] = {
            "agreement": float(np.mean(people == judge)),
            "judge_yes_people_no": int(np.sum(judge & ~people)),
            "judge_no_people_yes": int(np.sum(~judge & people)),
            "people_yes": int(people.sum()),
        }
    s = out["questions"]["success"]
    out["agreement_success"] = s["agreement"]
    out["false_accepts"] = s["judge_yes_people_no"]
    out["false_rejects"] = s["judge_no_people_yes"]
    out["false_accept_rate"] = s["judge_yes_people_no"] / max(1, len(rows))
    return out


def report(a):
    with open(a.labels) as f:
        labels = json.load(f)["labels"]
    verdicts = read_verdicts(a.verdicts)
    out = compare(labels, verdicts, a.split)
    if a.by_kind:
        traces = read_traces(a.traces)
        kinds = {}
        for n in labels:
            if a.split != "all" and split_of(n) != a.split:
                continue
            k = traces[n][0]["kind"]
            d = kinds.setdefault(k, {"traces": 0, "people_success": 0, "judge_success": 0, "agree": 0,
                                     "judge_reasons_of_people_failures": {}})
            p, j = labels[n]["final"]["success"], verdicts[n]["success"]
            d["traces"] += 1
            d["people_success"] += p
            d["judge_success"] += j
            d["agree"] += p == j
            if not p:
                r = verdicts[n]["reason"]
                d["judge_reasons_of_people_failures"][r] = d["judge_reasons_of_people_failures"].get(r, 0) + 1
        out["by_kind"] = kinds
    print(json.dumps(out, indent=2))


def run_judge(binary, recording, config, overrides, workdir):
    import subprocess

    cfg = dict(config)
    cfg["judge"] = dict(config.get("judge", {})) | overrides
    path = os.path.join(workdir, "record.json")
    with open(path, "w") as f:
        json.dump(cfg, f)
    r = subprocess.run([binary, "judge", "--config", path, recording], capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"{binary} judge: exit {r.returncode}: {r.stderr.strip()}")
    return {v["group"]: v for v in (json.loads(line) for line in r.stdout.splitlines() if line.strip())}


def agreement_of(labels, verdicts, question, judge_answer, split="calibration"):
    rows = [n for n in sorted(labels) if split_of(n) == split]
    return float(np.mean([labels[n]["final"][question] == judge_answer(verdicts[n]) for n in rows]))


def fit_recognisable(labels, judged):
    """Shape and size thresholds: the judge's `recognisable` against people's. judged[percentile] holds the
    verdicts at that shape percentile; the tolerance and the size range are searched on the verdicts."""
    best = None
    for percentile, verdicts in judged.items():
        for tol in [round(0.05 + 0.005 * i, 3) for i in range(71)]:
            for lo in (0.5, 0.6, 0.65, 0.7, 0.75, 0.8):
                for hi in (1.3, 1.4, 1.5, 1.6, 1.7, 1.8):
                    def answer(v, tol=tol, lo=lo, hi=hi):
                        return (v["strokes"] > 0 and lo <= v["size_ratio"] <= hi and v["nearest_letter"] == v["task"]
                                and v["shape_distance"] <= tol)
                    a = agreement_of(labels, verdicts, "recognisable", answer)
                    key = (a, -abs(tol - 0.1), -abs((percentile or 90.0) - 90))
                    if best is None or key > best[0]:
                        best = (key, {"shape_percentile": percentile, "shape_tolerance": tol, "size_ratio_min": lo,
                                      "size_ratio_max": hi})
    return best[1], best[0][0]


def fit_stopped(labels, judged):
    """Stall thresholds: the judge's `stopped` against people's. judged[(fraction, floor, edge)] holds the
    verdicts with that slow-speed threshold and edge; the allowed slow time is searched on the verdicts."""
    best = None
    for (fraction, floor, edge), verdicts in judged.items():
        for min_s in (0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6, 0.8, 1.0):
            for of_time in (0.0, 0.02, 0.04, 0.08):
                def answer(v, min_s=min_s, of_time=of_time):
                    return v["strokes"] > 0 and v["longest_slow_s"] > max(min_s, of_time * v["commanded_time_s"])
                a = agreement_of(labels, verdicts, "stopped", answer)
                if best is None or a > best[0]:
                    best = (a, {"stall_speed_fraction": fraction, "stall_speed_floor_mm_s": floor,
                                "stall_edge_fraction": edge, "stall_min_s": min_s, "stall_fraction_of_time": of_time})
    return best[1], best[0]


# Stage 2 moves these on success alone, from the per-question fits.
SUCCESS_SEARCH = {
    "shape_tolerance": [round(0.05 + 0.01 * i, 2) for i in range(36)],
    "stroke_tolerance": [0.10, 0.15, 0.20, 0.25, 0.30],
    "last_stroke_min_fraction": [0.5, 0.6, 0.75, 0.85, 0.9],
    "stall_min_s": [0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6, 0.8, 1.0],
}


def calibrate(a):
    """Fits the judge to people on the calibration half: first each question on its own (recognisable: the
    shape measure's percentile and tolerance, the size range; stopped: the stall's speed, edge and time),
    then a coordinate descent on success (a false accept counting twice a false reject). Reports the start,
    each stage, and the held-out half."""
    import tempfile

    with open(a.labels) as f:
        labels = json.load(f)["labels"]
    with open(a.config) as f:
        config = json.load(f)
    start = dict(config.get("judge", {}))
    with tempfile.TemporaryDirectory() as work:
        recording = os.path.join(work, "traces_recording.h5")
        to_recording(argparse.Namespace(traces=a.traces, out=recording, quiet=True))

        def judge(overrides):
            return run_judge(a.binary, recording, config, overrides, work)

        verdicts = judge(start)
        report_ = {"start": {"judge": start, "calibration": compare(labels, verdicts, "calibration"),
                             "held_out": compare(labels, verdicts, "held-out")}}
        current = dict(start)
        if current.get("shape_measure", "closest_points") == "closest_points":
            judged = {p: judge(current | {"shape_percentile": p}) for p in (75.0, 80.0, 85.0, 90.0, 95.0)}
        else:
            judged = {None: judge(current)}
        fit, agreement = fit_recognisable(labels, judged)
        if fit["shape_percentile"] is None:
            del fit["shape_percentile"]
        current |= fit
        print(f"recognisable: {fit}: agreement {agreement:.3f}", file=sys.stderr)
        judged = {}
        for fraction in (0.1, 0.15, 0.3, 0.5):
            for floor in (1.0, 3.0):
                for edge in (0.02, 0.05, 0.1):
                    judged[(fraction, floor, edge)] = judge(
                        current | {"stall_speed_fraction": fraction, "stall_speed_floor_mm_s": floor,
                                   "stall_edge_fraction": edge})
        fit, agreement = fit_stopped(labels, judged)
        current |= fit
        print(f"stopped: {fit}: agreement {agreement:.3f}", file=sys.stderr)
        report_["per_question"] = {"judge": dict(current), "calibration": compare(labels, judge(current), "calibration")}

        def errors(c):
            return c["false_rejects"] + 2 * c["false_accepts"]

        best_c = report_["per_question"]["calibration"]
        best = errors(best_c)
        for sweep in range(a.sweeps):
            changed = False
            for key, values in SUCCESS_SEARCH.items():
                for v in values:
                    c = compare(labels, judge(current | {key: v}), "calibration")
                    if errors(c) < best:
                        best, best_c, current, changed = errors(c), c, current | {key: v}, True
                        print(f"success, sweep {sweep + 1}: {key} = {v}: {c['false_accepts']} FA, "
                              f"{c['false_rejects']} FR", file=sys.stderr)
            if not changed:
                break
        report_["calibrated"] = {"judge": current, "calibration": best_c,
                                 "held_out": compare(labels, judge(current), "held-out")}
    print(json.dumps(report_, indent=2))


def final_and_single(labels, name, question="success"):
    return labels[name]["final"][question], [r[question] for k, r in labels[name].items() if k != "final"]


def ceiling(a):
    with open(a.labels) as f:
        labels = json.load(f)["labels"]
    verdicts = read_verdicts(a.verdicts)
    out = {}
    for sp in ("calibration", "held-out", "all"):
        rows = [n for n in sorted(labels) if sp == "all" or split_of(n) == sp]
        out[sp] = {"traces": len(rows)}
        for q in QUESTIONS:
            person, judge = [], []
            unanimous, contested = [0, 0, 0], [0, 0, 0]  # traces, judge agrees with the final answer, judge yes where people no
            for n in rows:
                final, single = final_and_single(labels, n, q)
                j = verdicts[n][JUDGE_ANSWER[q]]
                for i, r in enumerate(single):
                    others = single[:i] + single[i + 1:]
                    yes = sum(others)
                    if 2 * yes == len(others):
                        continue  # the others tie: no majority to agree with
                    person.append(r == (2 * yes > len(others)))
                    judge.append(j == (2 * yes > len(others)))
                c = unanimous if len(set(single)) == 1 else contested
                c[0] += 1
                c[1] += j == final
                c[2] += j and not final
            out[sp][q] = {"leave_one_out_pairs": len(person), "person_vs_others": float(np.mean(person)),
                          "judge_vs_same_majorities": float(np.mean(judge)),
                          "unanimous": {"traces": unanimous[0], "judge_agrees": unanimous[1], "judge_yes_people_no": unanimous[2]},
                          "contested": {"traces": contested[0], "judge_agrees": contested[1], "judge_yes_people_no": contested[2]}}
    print(json.dumps(out, indent=2))


def longest_run_s(mask, dt):
    best = run = 0
    for m in mask:
        run = run + 1 if m else 0
        best = max(best, run)
    return best * dt


def rests(tip, force, floor_mm_s, edge_fraction):
    """The longest time slower than the floor inside the strokes' middles and inside their ends (by arc
    length), s; the speed a 20 ms central difference, as the judge's."""
    dt, w = 1.0 / RATE_HZ, 2
    speed = np.full(len(tip), np.inf)
    speed[w:-w] = np.linalg.norm(tip[2 * w:, :2] - tip[:-2 * w, :2], axis=1) * 1e3 / (2 * w * dt)
    middle = ends = 0.0
    for b, e in contact_runs(force):
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(tip[b:e, :2], axis=0), axis=1))])
        inside = (arc >= edge_fraction * arc[-1]) & (arc <= (1 - edge_fraction) * arc[-1])
        slow = speed[b:e] < floor_mm_s
        middle = max(middle, longest_run_s(slow & inside, dt))
        ends = max(ends, longest_run_s(slow & ~inside, dt))
    return middle, ends


def stops(a):
    with open(a.labels) as f:
        labels = json.load(f)["labels"]
    verdicts = read_verdicts(a.verdicts)
    traces = read_traces(a.traces)
    rows = sorted(labels)
    # Every other check of the judge passed: the verdict succeeded, or failed as a stall (every check before
    # it in the judge's order passed) and is recognisable (the one check after it: the shape's tolerance).
    others_ok = {n: verdicts[n]["success"] or (verdicts[n]["reason"] == "stall" and verdicts[n]["recognisable"])
                 for n in rows}

    def score(names, stopped):
        ok = {n: others_ok[n] and not stopped[n] for n in names}
        people = {n: labels[n]["final"]["success"] for n in names}
        return {"traces": len(names), "success_agreement": sum(ok[n] == people[n] for n in names),
                "false_accepts": sum(ok[n] and not people[n] for n in names),
                "false_rejects": sum(not ok[n] and people[n] for n in names),
                "stopped_agreement": sum(stopped[n] == labels[n]["final"]["stopped"] for n in names)}

    halves = {sp: [n for n in rows if split_of(n) == sp] for sp in ("calibration", "held-out")}
    shipped = {n: verdicts[n]["stopped"] for n in rows}
    tried = []
    for floor in (2.0, 3.0, 4.0, 5.0):
        for edge in (0.0, 0.02, 0.05, 0.1):
            measured = {n: rests(traces[n][1], traces[n][2], floor, edge) for n in rows}
            for middle_s in (0.4, 0.5, 0.6, 0.7, 0.8, 1.0, 1.2):
                for ends_s in (0.5, 0.75, 1.0, 1.25, 1.5, 2.0, math.inf):
                    stopped = {n: measured[n][0] > middle_s or measured[n][1] > ends_s for n in rows}
                    cal = score(halves["calibration"], stopped)
                    tried.append((cal["success_agreement"] - cal["false_accepts"], -len(tried),
                                  {"floor_mm_s": floor, "edge_fraction": edge, "middle_s": middle_s,
                                   "ends_s": ends_s if ends_s != math.inf else None, "calibration": cal,
                                   "held_out": score(halves["held-out"], stopped)}))
    tried.sort(key=lambda t: t[:2], reverse=True)
    # This measure with the shipped judge's values (3 mm/s, 2 %, 0.5 s, no rest at the ends counted): how
    # closely it reproduces the judge's own "stopped", and its scores, the fair comparison for the others.
    replica = {n: rests(traces[n][1], traces[n][2], 3.0, 0.02)[0] > 0.5 for n in rows}
    print(json.dumps({"shipped": {sp: score(names, shipped) for sp, names in halves.items()},
                      "replica_of_shipped": {sp: score(names, replica) for sp, names in halves.items()},
                      "replica_equals_judge_where_others_ok": [
                          sum(replica[n] == shipped[n] for n in rows if others_ok[n]), sum(others_ok.values())],
                      "tried": len(tried), "best_on_calibration": [t[2] for t in tried[:5]]}, indent=2))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    c = sub.add_parser("collect")
    c.add_argument("out")
    c.add_argument("recordings", nargs="+", help="KIND=RECORDING.h5, or KIND=RECORDING.h5::GROUP,GROUP,... for some of its groups")
    c.add_argument("--append", action="store_true", help="keep OUT's traces and ids, add these under new ids")
    c.add_argument("--broken", type=int, default=0)
    c.add_argument("--seed", type=int, default=1)
    r = sub.add_parser("render")
    r.add_argument("traces")
    r.add_argument("outdir")
    r.add_argument("--per-sheet", type=int, default=4)
    r.add_argument("--seed", type=int, default=2)
    r.add_argument("--ids", help="a file of trace ids (whitespace-separated): render only these")
    t = sub.add_parser("to-recording")
    t.add_argument("traces")
    t.add_argument("out")
    m = sub.add_parser("merge-labels")
    m.add_argument("traces")
    m.add_argument("out")
    m.add_argument("--labelling", nargs="+", action="append", required=True, metavar="NAME FILE",
                   help="a labelling's name and its JSON-lines files (repeat for each labelling)")
    m.add_argument("--disputed", help="write the ids whose labels tie on any question to this file")
    al = sub.add_parser("add-labels")
    al.add_argument("traces")
    al.add_argument("labels", help="an existing labels.json, updated in place")
    al.add_argument("--labelling", nargs="+", action="append", required=True, metavar="NAME FILE",
                    help="a labelling's name, then its JSON-lines files (repeat for each labelling)")
    al.add_argument("--disputed", help="write the ids whose labels tie on any question to this file")
    q = sub.add_parser("report")
    q.add_argument("traces")
    q.add_argument("labels")
    q.add_argument("verdicts", help="JSON lines of `tempo-evaluate judge` on the to-recording file")
    q.add_argument("--split", choices=["calibration", "held-out", "all"], default="held-out")
    q.add_argument("--by-kind", action="store_true", help="also per kind of trace")
    k = sub.add_parser("calibrate")
    k.add_argument("traces")
    k.add_argument("labels")
    k.add_argument("--config", default="data/configs/record.json", help="record config whose judge is the start")
    k.add_argument("--binary", default="build/apps/tempo-evaluate")
    k.add_argument("--sweeps", type=int, default=3)
    for name in ("ceiling", "stops"):
        x = sub.add_parser(name)
        x.add_argument("traces")
        x.add_argument("labels")
        x.add_argument("verdicts", help="JSON lines of `tempo-evaluate judge` on the to-recording file")
    a = p.parse_args()
    {"collect": collect, "render": render, "to-recording": to_recording, "merge-labels": merge_labels,
     "add-labels": add_labels,
     "report": report, "calibrate": calibrate, "ceiling": ceiling, "stops": stops}[a.command](a)


if __name__ == "__main__":
    main()
