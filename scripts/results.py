#!/usr/bin/env python3
"""Regenerates docs/results.md and the figure table of README.md from the
benchmarks' JSON output, so that no figure is copied by hand.

    scripts/results.py --run            # run the three benchmarks, then write
    scripts/results.py --run --quick    # the same with their --quick options
    scripts/results.py                  # only rewrite from the JSON already there
    scripts/results.py --check          # exit 1 when the files differ from the JSON

The benchmarks run in --work (default vitruvian-out/results: rendered
scenes, plots, videos); the JSON they write is kept in --json-dir (default
docs/bench, committed beside results.md so that the document can be
regenerated without running anything):

    optim.json     vitruvian bench optim    (bench-optim.json)
    track.json     vitruvian bench track    (bench-track.json)
    localize.json  vitruvian bench localize (bench_localize.json)
    real.json      vitruvian bench real     (bench-real.json; needs the data folder's video/)
    localize_real.json  vitruvian bench localize --real (bench_localize_real.json; needs
                   the data folder's stereo/oakd-overhead/)
    runs.json      the command lines, the seconds each took, machine, commit
    extra/*.json   optional: further benchmarks (real footage, real sensors),
                   each shown in its own section

A benchmark whose file is missing is reported as not measured. Python 3
standard library only.
"""

import argparse
import datetime
import json
import os
import platform
import shlex
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
README_BEGIN = "<!-- results:begin (scripts/results.py writes this table) -->"
README_END = "<!-- results:end -->"

# The thesis' own figures, for the tables' reference columns.
THESIS_TRACK = {  # Tables 6.6 / 6.8 (30 runs, the tuned parameters), mm
    "A": "94 +- 14 (Table 6.6), 84 +- 13 (Table 6.8)",
    "B": "194 +- 32 (6.6), 197 +- 21 (6.8)",
    "C": "200 +- 123 (6.6), 205 +- 142 (6.8)",
}
THESIS_STUDY = {  # Table 6.2: particles -> (A, B) mean +- sd, mm
    "100": ((111.4, 31.4), (140.4, 53.9)),
    "250": ((90.2, 16.4), (99.6, 38.1)),
    "500": ((83.8, 19.6), (94.6, 35.7)),
    "750": ((81.5, 19.2), (89.2, 39.0)),
    "1000": ((78.2, 17.2), (88.8, 32.9)),
}
THESIS_SECONDS_PER_FRAME = {"thesis-accuracy": 4.46, "thesis-speed": 1.97}  # Table 6.8
THESIS_LOCALIZE = {  # Table 6.1, RMSE cm / % tracked, (with, without) velocity
    "industry1": {"person": ("26.5 / 100", "38.3 / 84.8"), "table": ("60.3 / 100", "21.8 / 69.7"),
                  "robot": ("87.8 / 95.5", "111.8 / 98.5")},
    "industry2": {"person": ("42.7 / 100", "31.8 / 94.8"), "table": ("43.5 / 100", "27.5 / 100"),
                  "robot": ("12.1 / 98.7", "17.7 / 96.1")},
    "industry3": {"person": ("19.6 / 100", "14.7 / 100"), "table": ("24.9 / 100", "22.5 / 90.9"),
                  "robot": ("17.1 / 100", "29.3 / 100")},
}
LEVY_MAXIMUM = 396.14  # Eq. 6.12's global maximum
# The plots each benchmark draws, kept beside its JSON as NAME-PLOT.png.
PLOTS = {"optim": ["levy5_fitness.png", "kpf_vs_pf.png"], "track": ["particle_study.png"],
         "localize": [], "real": [], "real_thesis": [], "localize_real": []}
# bench track's own defaults, to say when a run was reduced.
TRACK_DEFAULTS = {"seeds": 10, "study_runs": 10}
# The file each benchmark writes into its --out folder.
JSON_FILES = {"optim": "bench-optim.json", "track": "bench-track.json",
              "localize": "bench_localize.json", "real": "bench-real.json",
              "real_thesis": "bench-real.json",
              "localize_real": "bench_localize_real.json"}


def fmt(v, digits=1):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if abs(v) >= 1e5:  # three significant digits: 19,989,274 -> 20,000,000
            return "{:,.0f}".format(float("%.3g" % v))
        if v != 0 and abs(v) < 1e-3:
            return "%.2g" % v
        return "%.*f" % (digits, v)
    return str(v)


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except FileNotFoundError:
        return None
    except (OSError, json.JSONDecodeError) as e:
        sys.exit("results.py: error: %s: %s" % (path, e))


# --------------------------------------------------------------------------
# Running the benchmarks


def machine():
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    commit = "unknown"
    try:
        commit = subprocess.run(["git", "-C", ROOT, "describe", "--always", "--dirty"],
                                capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    return {"cpu": cpu, "hardware_threads": os.cpu_count(), "system": platform.platform(),
            "commit": commit}


# A short bench track whose work is the presets' timing (the first 40 frames of
# A); the figures of its one seed and 100-particle study are not used.
SPEED_ARGS = ["bench", "track", "--sequences", "A", "--seeds", "1", "--max-frames", "40",
              "--speed-frames", "40", "--particles", "100", "--study-sequences", "A",
              "--study-runs", "1"]


def run_one(binary, argv, out):
    """Runs `vitruvian ARGV --out OUT`; returns the seconds it took."""
    cmd = [binary] + argv + ["--out", out, "--no-progress"]
    print("results.py: " + " ".join(shlex.quote(c) for c in cmd), flush=True)
    t0 = time.monotonic()
    with open(os.devnull, "w") as devnull:
        rc = subprocess.run(cmd, stdout=devnull, cwd=ROOT).returncode
    if rc != 0:
        sys.exit("results.py: error: '%s' exited with %d" % (" ".join(argv), rc))
    return round(time.monotonic() - t0, 1)


def run_benchmarks(args):
    binary = args.bin
    if not os.access(binary, os.X_OK):
        sys.exit("results.py: error: --bin: '%s' is not an executable (build it first: "
                 "cmake --preset release && cmake --build --preset release)" % binary)
    quick = ["--quick"] if args.quick else []
    plan = [
        ("optim", ["bench", "optim"] + quick + shlex.split(args.optim_args)),
        ("track", ["bench", "track"] + quick + shlex.split(args.track_args)),
        ("localize", ["bench", "localize"] + quick + shlex.split(args.localize_args)),
        ("real", ["bench", "real", "--seeds", "10"] + shlex.split(args.real_args)),
        ("real_thesis", ["bench", "real", "--preset", "thesis-accuracy"]),
        ("localize_real", ["bench", "localize", "--real"]),
    ]
    os.makedirs(args.json_dir, exist_ok=True)
    runs_path = os.path.join(args.json_dir, "runs.json")
    where = machine()  # the source the binary was built from, before anything changes

    def record(name, command, seconds):
        runs = load(runs_path) or {"runs": {}}
        runs["machine"] = {k: v for k, v in where.items() if k != "commit"}
        runs["runs"][name] = {"command": command, "seconds": seconds, "commit": where["commit"]}
        write_atomic(runs_path, json.dumps(runs, indent=2) + "\n")

    for name, argv in plan:
        if args.only and name not in args.only:
            continue
        out = os.path.join(args.work, name)
        seconds = run_one(binary, argv, out)
        if not os.path.exists(os.path.join(out, JSON_FILES[name])):
            print("results.py: bench %s wrote no JSON (skipped: no data?); its figures are kept"
                  % name)
            continue
        with open(os.path.join(out, JSON_FILES[name]), encoding="utf-8") as f:
            write_atomic(os.path.join(args.json_dir, name + ".json"), f.read())
        for plot in PLOTS[name]:
            target = os.path.join(args.json_dir, "%s-%s" % (name, plot))
            if os.path.exists(os.path.join(out, plot)):
                shutil.copyfile(os.path.join(out, plot), target + ".tmp")
                os.replace(target + ".tmp", target)
            elif os.path.exists(target):
                os.remove(target)  # not drawn this time: no stale plot beside new figures
        record(name, "vitruvian " + " ".join(shlex.quote(c) for c in argv), seconds)

    # The presets' speed, best of N short runs: on a shared machine the
    # fastest run is the one least disturbed by other work.
    if args.speed_runs > 0 and (not args.only or "speed" in args.only):
        best, fps, seconds = {}, {}, 0.0
        for i in range(args.speed_runs):
            out = os.path.join(args.work, "speed", str(i))
            corpus = ["--corpus", os.path.join(args.work, "speed", "corpus")]
            seconds += run_one(binary, SPEED_ARGS + corpus, out)
            for preset, v in load(os.path.join(out, JSON_FILES["track"]))["speed"].items():
                fps.setdefault(preset, []).append(round(v["fps"], 1))
                if preset not in best or v["ms_per_frame"] < best[preset]["ms_per_frame"]:
                    best[preset] = v
        write_atomic(os.path.join(args.json_dir, "speed.json"),
                     json.dumps({"runs": args.speed_runs, "speed": best, "fps_of_each_run": fps},
                                indent=2) + "\n")
        record("speed", "vitruvian " + " ".join(SPEED_ARGS) + "  (best of %d)" % args.speed_runs,
               round(seconds, 1))


def write_atomic(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


# --------------------------------------------------------------------------
# The sections of results.md


def plot(json_dir, name, file, caption):
    """The Markdown image of a kept plot as a list of lines: none without one."""
    path = os.path.join(json_dir, "%s-%s" % (name, file))
    if not os.path.exists(path):
        return []
    return ["\n![%s](bench/%s-%s)\n" % (caption, name, file)]


def how(runs, name):
    r = (runs or {}).get("runs", {}).get(name)
    if not r:
        return ""
    return "Measured with `%s` (%.0f s, release build of commit %s).\n" % (
        r["command"], r["seconds"], r.get("commit", "unknown"))


def optim_section(o, runs, json_dir):
    s = ["## Optimisation engines (`vitruvian bench optim`, thesis ch. 3 and 6.3.2)\n"]
    if o is None:
        return s + ["Not measured: run `scripts/results.py --run` (or `--only optim`).\n"]
    c = o["config"]
    s.append(how(runs, "optim"))
    s.append("Seed %s, %s threads; GA: population %s, %s generations, %s runs per mutation "
             "rate; KPF vs CONDENSATION: %s seeds of %s frames per particle count, I = %s, "
             "H_0 = %s B.\n" % (c["seed"], c["threads"], c["levy_population"],
                                c["levy_generations"], c["levy_runs"], c["kpf_seeds"],
                                c["kpf_frames"], c["kpf_iterations"], c["kpf_bandwidth_scale"]))
    s.append("### GA on the scaled Levy No. 5 (Fig. 6.15b)\n")
    rows = [[fmt(v["p_m"], 2), fmt(v["final_mean_best"]), fmt(100 * v["share_within_1"], 0) + " %"]
            for v in o["levy5"].values()]
    s.append(table(["p_m", "final mean best fitness", "runs within 1.0 of %.2f" % LEVY_MAXIMUM],
                   rows))
    s.append("\nThe thesis (Fig. 6.15b): p_m = 0.01 converges slowest; 0.05 and 0.10 do much "
             "better and end close together.\n")
    s += plot(json_dir, "optim", "levy5_fitness.png", "mean best fitness per generation")
    s.append("### Mean shift: true modes of Gaussian mixtures found\n")
    rows = []
    for dim, kernels in o["mean_shift"].items():
        for kernel, v in kernels.items():
            rows.append([dim, kernel, fmt(100 * v["share_found"], 0) + " %", v["spurious_modes"],
                         fmt(v["mean_error"], 2), fmt(v["mean_iterations"])])
    s.append(table(["dimensions", "kernel", "modes found", "spurious modes",
                    "position error [sigma]", "iterations"], rows))
    k = o["kpf_vs_pf"]
    s.append("\n### Kernel particle filter against CONDENSATION (14-D, two false peaks)\n")
    rows = []
    for n, pf in k["pf"].items():
        kp = k["kpf"].get(n, {})
        rows.append([n, "%s +- %s" % (fmt(pf["rmse_mean"], 3), fmt(pf["rmse_sd"], 3)),
                     "%s +- %s" % (fmt(kp.get("rmse_mean"), 3), fmt(kp.get("rmse_sd"), 3)),
                     fmt(pf["ms_per_frame"], 2), fmt(kp.get("ms_per_frame"), 2),
                     fmt(pf["evaluations_per_frame"], 0), fmt(kp.get("evaluations_per_frame"), 0)])
    s.append(table(["particles", "PF RMSE", "KPF RMSE", "PF ms/frame", "KPF ms/frame",
                    "PF evaluations", "KPF evaluations"], rows))
    s += plot(json_dir, "optim", "kpf_vs_pf.png", "RMSE against particles")
    claims = ["KPF with %d particles: RMSE %s against the PF's %s with %d: %s" %
              (c_["kpf_particles"], fmt(c_["kpf_rmse"], 3), fmt(c_["pf_rmse"], 3),
               c_["pf_particles"], "matches" if c_["kpf_matches"] else "does not match")
              for c_ in k.get("fifth_of_the_particles", [])]
    if claims:
        s.append("\nChang et al.'s claim (a KPF with a fifth of the particles matches the PF):\n")
        s += ["- " + x for x in claims]
        s.append("")
    t = o["throughput"]
    s.append("### Throughput\n")
    s.append("Through the batch interface on %s threads: %s evaluations per second (observation: "
             "%s); one mean-shift iteration with N = %s, D = %s: %s ms.\n"
             % (t["threads"], fmt(t["evals_per_s"]), t["observation"], t["n"], t["d"],
                fmt(t["mean_shift_iteration_ms"], 2)))
    return s


def track_section(r, runs, json_dir, best_speed):
    s = ["## Pose tracker (`vitruvian bench track`, thesis 6.2.3, Tables 6.2 and 6.8)\n"]
    if r is None:
        return s + ["Not measured: run `scripts/results.py --run` (or `--only track`).\n"]
    c = r["config"]
    tracker = c.get("tracker", {})
    flt = tracker.get("filter", {})
    s.append(how(runs, "track"))
    s.append("Rendered corpus at 640x480, tracked from the ground truth's first pose with the "
             "subject's model; %s seeds from %s per sequence%s; tracker: %s particles, %s "
             "mean-shift iterations (the built-in default). mu_seq (Eq. 6.4), mean +- standard "
             "deviation over the seeds. The thesis' figures are for its own recordings of "
             "the same gestures.\n"
             % (c["seeds"], c["seed"],
                ", at most %s frames each" % c["max_frames"] if c.get("max_frames") else "",
                flt.get("particles", "?"), flt.get("mean_shift_iterations", "?")))
    reduced = []
    if c["seeds"] < TRACK_DEFAULTS["seeds"]:
        reduced.append("%s seeds per sequence instead of %d" % (c["seeds"], TRACK_DEFAULTS["seeds"]))
    if r.get("particle_study") and c["study_runs"] < TRACK_DEFAULTS["study_runs"]:
        reduced.append("%s runs per particle count instead of %d"
                       % (c["study_runs"], TRACK_DEFAULTS["study_runs"]))
    if reduced:
        s.append("**Reduced run:** %s, to keep the run short; the means "
                 "move by about their standard deviation between seed sets.\n"
                 % " and ".join(reduced))
    rows = [[name, "%s +- %s" % (fmt(v["mean_mm"], 0), fmt(v["sd_mm"], 0)), len(v["runs"]),
             THESIS_TRACK.get(name, "")] for name, v in r["sequences"].items()]
    s.append(table(["sequence", "mu_seq [mm]", "runs", "thesis [mm]"], rows))
    if r.get("particle_study"):
        s.append("\n### Particle study (Table 6.2, Fig. 6.11)\n")
        s.append("%s runs per count (seeds from %d).\n" % (c["study_runs"], c["seed"] + 1000))
        study = r["particle_study"]
        counts = list(next(iter(study.values())).keys())
        rows = []
        for seq, by_n in study.items():
            rows.append([seq] + ["%s +- %s" % (fmt(by_n[n]["mean_mm"], 0), fmt(by_n[n]["sd_mm"], 0))
                                 for n in counts])
            idx = {"A": 0, "B": 1}.get(seq)
            if idx is not None:
                rows.append(["thesis " + seq] + [
                    "%.0f +- %.0f" % THESIS_STUDY[n][idx] if n in THESIS_STUDY else "-"
                    for n in counts])
        s.append(table(["particles"] + counts, rows))
        s += plot(json_dir, "track", "particle_study.png", "mu_seq against particles")
    speed = (best_speed or {}).get("speed") or r.get("speed")
    if speed:
        s.append("\n### Speed per preset at 640x480\n")
        if best_speed:
            sr = (runs or {}).get("runs", {}).get("speed", {})
            s.append("Best of %d runs of `%s` (release build of commit %s) on the first 40 "
                     "frames of A (fps of each run: %s); mu_seq is over those 40 frames.\n"
                     % (best_speed["runs"], sr.get("command", "bench track").split("  (")[0],
                        sr.get("commit", "unknown"),
                        "; ".join("%s %s" % (k, ", ".join(fmt(x) for x in v))
                                  for k, v in best_speed["fps_of_each_run"].items())))
        else:
            s.append("One run, on the first frames of the first sequence (see the JSON's "
                     "`config`); mu_seq is over those frames.\n")
        rows = []
        for name, v in speed.items():
            f = v.get("ms_filter_stages", {})
            thesis = THESIS_SECONDS_PER_FRAME.get(name)
            rows.append([name, "%d x %d" % (v["particles"], v["mean_shift_iterations"]),
                         fmt(v["fps"]), fmt(v["ms_per_frame"]), fmt(v["evals_per_s"], 0),
                         fmt(v["ms_features"]), fmt(v["ms_filter"]),
                         " / ".join(fmt(f.get(k)) for k in
                                    ("likelihood", "prior", "mean_shift", "proposal")),
                         fmt(v.get("ms_refine")), fmt(v.get("mu_seq_mm"), 0),
                         "%.2f s" % thesis if thesis else ""])
        s.append(table(["preset", "particles x I", "fps", "ms/frame", "evaluations/s",
                        "features ms", "filter ms", "likelihood / prior / mean shift / "
                        "proposal ms", "refine ms", "mu_seq [mm]", "thesis per frame"], rows))
        s.append("")
    return s


def rmse_tracked(v):
    if not v:
        return "-"
    if v.get("tracked_pct", 0) <= 0:
        return "never tracked"
    return "%s / %s" % (fmt(v.get("rmse_cm")), fmt(v.get("tracked_pct")))


def localize_section(r, runs):
    s = ["## Person localization (`vitruvian bench localize`, thesis 6.1, Table 6.1)\n"]
    if r is None:
        return s + ["Not measured: run `scripts/results.py --run` (or `--only localize`).\n"]
    s.append(how(runs, "localize"))
    s.append("Rendered scenes: the robot cells `industry1-3` seen from above by a stereo camera, "
             "`crossing` and `corridor` by a time-of-flight camera. RMSE in cm / per cent of "
             "the frames in which the sensor sees the object that it is tracked. The thesis' "
             "figures are for its own recordings of an industrial cell (Table 6.1).\n")
    rows = []
    for scene, objs in r["tracking"].items():
        name = scene.split("/")[0]
        for obj, v in objs.items():
            kind = obj.rsplit("_", 1)[0]
            th = THESIS_LOCALIZE.get(name, {}).get(kind)
            w, wo = v.get("with_velocity", {}), v.get("without_velocity", {})
            rows.append([scene, obj, rmse_tracked(w), rmse_tracked(wo),
                         th[0] if th else "", th[1] if th else ""])
    s.append(table(["scene/sensor", "object", "with velocity", "without velocity",
                    "thesis with", "thesis without"], rows))
    if r.get("mot"):
        s.append("\n### CLEAR MOT (with velocity)\n")
        rows = [[k, fmt(v["mota"], 2), fmt(v["motp_cm"]), v["id_switches"]]
                for k, v in r["mot"].items()]
        s.append(table(["scene/sensor", "MOTA", "MOTP [cm]", "identity switches"], rows))
    s.append("\n### Stereo on real pairs with true disparity\n")
    if r.get("stereo"):
        rows = []
        for pair, methods in r["stereo"].items():
            for method, v in methods.items():
                rows.append([pair, method, fmt(100 * v["bad1"]) + " %", fmt(100 * v["bad2"]) + " %",
                             fmt(100 * v["density"]) + " %", fmt(v["ms"], 0)])
        s.append(table(["pair", "method", "bad > 1 px", "bad > 2 px", "density", "ms"], rows))
        s.append("\n`block`: the block matcher of thesis 4.3.1 with shiftable windows; `bm`, "
                 "`sgbm`: OpenCV's StereoBM and StereoSGBM. Bad pixels among the estimated "
                 "ones; density over the pixels with truth.\n")
    else:
        s.append("Skipped: no data folder (`VITRUVIAN_DATA`).\n")
    if r.get("speed"):
        s.append("### Speed\n")
        rows = [[k, fmt(v["fps"]), fmt(v["ms"])] for k, v in r["speed"].items()]
        s.append(table(["input", "fps", "ms per frame"], rows))
        s.append("")
    return s


def flatten(prefix, v, out):
    if isinstance(v, dict):
        for k, x in v.items():
            flatten(prefix + "." + k if prefix else k, x, out)
    elif isinstance(v, list) and all(not isinstance(x, (dict, list)) for x in v) and len(v) <= 8:
        out.append((prefix, ", ".join(fmt(x) for x in v)))
    elif isinstance(v, list):
        for i, x in enumerate(v):
            flatten("%s[%d]" % (prefix, i), x, out)
    else:
        out.append((prefix, fmt(v, 2)))


def extra_sections(bench_dir):
    """Further benchmarks (real footage, real sensors) as key/value tables;
    a benchmark with its own layout can get a renderer of its own here."""
    s = ["## Real footage and real sensors\n"]
    folder = os.path.join(bench_dir, "extra")
    files = sorted(f for f in os.listdir(folder) if f.endswith(".json")) \
        if os.path.isdir(folder) else []
    if not files:
        return s + ["<!-- Place for the real-footage tracking and real-sensor localization "
                    "benchmarks: their JSON under docs/bench/extra/ appears here. -->\n"
                    "Not measured yet: benchmarks on real footage (pose tracking) and real "
                    "sensors (localization) write their JSON into `%s/extra/`.\n"
                    % os.path.relpath(bench_dir, ROOT)]
    for f in files:
        data = load(os.path.join(folder, f))
        rows = []
        flatten("", data, rows)
        s.append("### %s\n" % f[:-5])
        s.append(table(["key", "value"], rows[:200]))
        s.append("")
    return s


# --------------------------------------------------------------------------
# The README's short table


def real_section(r, runs):
    s = ["## Pose tracking on real footage (`vitruvian bench real`)\n"]
    if not r:
        return s + ["Not measured (bench real needs the data folder's `video/` clips).\n"]
    s.append(how(runs, "real"))
    s.append("Real clips with reference 2D keypoints from modern estimators (two such "
             "estimators agree to 0.03-0.04 shoulder widths on arms). Errors in shoulder widths "
             "(sw) of the reference; arms: the mean over elbows and wrists. Each clip is started "
             "from the reference's first frame (the keypoint fit, with the person's proportions) "
             "and automatically (face and hands, thesis 5.5; scored from the first lock on). "
             "Working size %s px on the longer side (a start whose person's shoulders would be "
             "under 70 px there, judged from the keypoints or the first face, goes up to 1280; "
             "the table gives each run's), %s "
             "particles x %s mean-shift iterations. Each start runs with seeds %s to %s: the "
             "columns give the first seed's run, \"arms over seeds\" the mean and standard "
             "deviation of all.\n"
             % (r["config"]["working_size"], r["config"]["particles"],
                r["config"]["mean_shift_iterations"], r["config"]["seed"],
                r["config"]["seed"] + r["config"].get("seeds", 1) - 1))
    rows = []
    for name, c in r["clips"].items():
        for mode in ("reference", "automatic"):
            if mode not in c:
                continue
            m = c[mode]
            pj = m.get("per_joint_sw", {})
            over = ("%s +- %s" % (fmt(m.get("arms_sw_mean"), 3), fmt(m.get("arms_sw_sd"), 3))
                    if "arms_sw_mean" in m else "-")
            rows.append([name, mode, over, fmt(m.get("arms_sw"), 3),
                         fmt(100 * m["share_arms_under"], 1) + " %" if m.get("share_arms_under")
                         is not None else "-",
                         "never" if m.get("frames_to_lock") is None else str(m["frames_to_lock"]),
                         fmt(m.get("fit_rms_px")) if "fit_rms_px" in m else "-",
                         " / ".join(fmt(pj.get(j), 2) for j in ("head", "shoulder_right",
                                                               "shoulder_left")),
                         " / ".join(fmt(pj.get(j), 2) for j in ("elbow_right", "elbow_left",
                                                               "wrist_right", "wrist_left")),
                         fmt(m.get("ms_per_tracked_frame")), fmt(m.get("fps")),
                         "x".join(str(v) for v in m.get("working_size", [])) or "-"])
    s.append(table(["clip", "start", "arms over seeds (sw)", "arms (sw)", "frames under 0.5 sw",
                    "frames to lock",
                    "fit (px RMS)", "head / shoulders R, L (sw)", "elbows R, L / wrists R, L (sw)",
                    "ms per tracked frame", "fps overall", "working size"], rows))
    s.append("Targets: started from the reference, arms <= 0.25 sw; started automatically, "
             "locked within 30 frames and arms <= 0.35 sw after it.\n")
    return s


def real_thesis_section(r, runs):
    """The thesis-accuracy preset on the same clips: its speed (a target) and accuracy."""
    if not r or not r.get("clips"):
        return []
    s = ["### The thesis-accuracy preset on real footage\n", how(runs, "real_thesis")]
    rows = []
    for name, c in r["clips"].items():
        for mode in ("reference", "automatic"):
            if mode in c:
                m = c[mode]
                rows.append([name, mode, fmt(m.get("arms_sw"), 3), fmt(m.get("ms_per_tracked_frame")),
                             fmt(m.get("fps")),
                             "x".join(str(v) for v in m.get("working_size", [])) or "-"])
    s.append(table(["clip", "start", "arms (sw)", "ms per tracked frame", "fps overall",
                    "working size"], rows))
    s.append("Targets: >= 30 fps on the 1920x1080 clip, >= 40 fps on a 640x480 one (soup is "
             "320x240). Its cue parameters were tuned for the thesis' own cues: on real footage "
             "they are far less accurate than the default's.\n")
    return s


def localize_real_section(r, runs):
    s = ["## Localization on a real stereo camera (`vitruvian bench localize --real`)\n"]
    if not r or "oakd-overhead" not in r:
        return s + ["Not measured (needs the data folder's `stereo/oakd-overhead/`).\n"]
    m = r["oakd-overhead"]
    s.append(how(runs, "localize_real"))
    s.append("The OAK-D overhead recording with nothing but its own calibration "
             "(`--stereo left.mp4 right.mp4 --calib calib.json`), scored from frame 120 against "
             "the recording's rough reference; method and what the run decides: "
             "[localization-real.md](localization-real.md).\n")
    s.append(table(["measure", "result", "target"], [
        ["reference people found within 0.3 m", fmt(100 * m["found_within_0.3m"]) + " %"
         + " (median %s m)" % fmt(m["median_error_m"], 3), ">= 90 %"],
        ["identities per walking pass (%d passes)" % m["passes"], fmt(m["identities_per_pass"], 2),
         "<= 1"],
        ["walking speed / reference", fmt(m["speed_ratio"], 3), "within 15 %"],
        ["false objects per frame (away from the image border)",
         "%s (%s)" % (fmt(m["false_objects_per_frame"], 3),
                      fmt(m["false_objects_inside_per_frame"], 3)), "<= 0.1"],
        ["frames per second at 1280x800", "%s (%s ms per frame, decoding %s ms more)"
         % (fmt(m["fps"]), fmt(m["ms_per_frame"]), fmt(m["ms_decode"])), ">= 10"]]))
    return s


def readme_rows(optim, track, localize, speed, extra_dir, real=None, localize_real=None,
                real_thesis=None):
    rows = []

    def arms(m):  # the mean over seeds where bench real ran several
        return m.get("arms_sw_mean", m.get("arms_sw"))

    if real and real.get("clips"):
        rows.append(["upper-body pose, real clips: arms (elbows, wrists) against reference "
                     "keypoints, started from the reference / automatically",
                     ", ".join("%s %s / %s sw" % (n, fmt(arms(c.get("reference", {})), 2),
                                                  fmt(arms(c.get("automatic", {})), 2))
                               for n, c in real["clips"].items())
                     + (" (means over %d seeds)" % real["config"]["seeds"]
                        if real["config"].get("seeds", 1) > 1 else ""),
                     "- (the thesis: own recordings, 3D markers)"])
    if real_thesis and real_thesis.get("clips"):
        rows.append(["frames per second on the real clips, thesis-accuracy, started from the "
                     "reference / automatically",
                     ", ".join("%s %s / %s fps" % (n, fmt(c.get("reference", {}).get("fps"), 0),
                                                   fmt(c.get("automatic", {}).get("fps"), 0))
                               for n, c in real_thesis["clips"].items()),
                     "thesis-accuracy: 4.46 s per frame (Table 6.8)"])
    if track:
        seq = track["sequences"]
        ab = [n for n in ("A", "B") if n in seq]
        if ab:
            rows.append(["upper-body pose, rendered " + " / ".join(ab) + " (mu_seq)",
                         " / ".join("%s +- %s mm" % (fmt(seq[n]["mean_mm"], 0),
                                                      fmt(seq[n]["sd_mm"], 0)) for n in ab),
                         "78-94 / 89-197 mm (own recordings, Tables 6.2, 6.6, 6.8)"])
        sp = (speed or {}).get("speed") or track.get("speed", {})
        names = [n for n in ("default", "thesis-accuracy") if n in sp]
        if names:
            rows.append(["frames per second at 640x480, %s (%s)%s"
                         % (" / ".join(names),
                            " / ".join("%d x %d" % (sp[n]["particles"],
                                                    sp[n]["mean_shift_iterations"])
                                       for n in names),
                            ", best of %d" % speed["runs"] if speed else ""),
                         " / ".join("%s fps" % fmt(sp[n]["fps"]) for n in names),
                         "thesis-accuracy: 4.46 s per frame (Table 6.8)"])
    if localize:
        people = [(o["with_velocity"]["rmse_cm"], o["with_velocity"]["tracked_pct"])
                  for objs in localize["tracking"].values()
                  for k, o in objs.items() if k.startswith("person") and "with_velocity" in o
                  and o["with_velocity"]["tracked_pct"] > 0]
        if people:
            rows.append(["people localized, rendered stereo and ToF scenes (RMSE / tracked)",
                         "%s-%s cm / %s-%s %%" % (fmt(min(p[0] for p in people)),
                                                  fmt(max(p[0] for p in people)),
                                                  fmt(min(p[1] for p in people), 0),
                                                  fmt(max(p[1] for p in people), 0)),
                         "19.6-42.7 cm / 75.7-100 % (Table 6.1, with velocity)"])
        for pair, m in localize.get("stereo", {}).items():
            if "block" in m and "sgbm" in m:
                rows.append(["stereo block matcher on `%s`, bad > 2 px" % pair,
                             "%s %% (SGBM %s %%)" % (fmt(100 * m["block"]["bad2"]),
                                                     fmt(100 * m["sgbm"]["bad2"])), "-"])
    if optim:
        claim = optim["kpf_vs_pf"].get("fifth_of_the_particles", [])
        if claim:
            c = claim[-1]
            rows.append(["KPF with a fifth of the particles against CONDENSATION (14-D)",
                         "%d vs %d particles: RMSE %s vs %s, %s"
                         % (c["kpf_particles"], c["pf_particles"], fmt(c["kpf_rmse"], 3),
                            fmt(c["pf_rmse"], 3), "matches" if c["kpf_matches"] else "worse"),
                         "matches (Chang et al., 3.3.2)"])
        lv = list(optim["levy5"].values())
        if lv:
            rows.append(["GA on Levy No. 5, p_m = " + " / ".join(fmt(v["p_m"], 2) for v in lv),
                         "final mean best " + " / ".join(fmt(v["final_mean_best"], 0) for v in lv),
                         "0.01 slowest, 0.05 and 0.10 alike (Fig. 6.15b)"])
    if not (real and real.get("clips")):
        rows.append(["*real footage, pose tracking*", "*not measured yet*", "-"])
    if localize_real and "oakd-overhead" in localize_real:
        m = localize_real["oakd-overhead"]
        rows.append(["people localized, real overhead stereo (OAK-D, its calibration only): "
                     "found within 0.3 m / identities per pass / false objects per frame / fps",
                     "%s %% / %s / %s / %s fps" % (fmt(100 * m["found_within_0.3m"]),
                                                    fmt(m["identities_per_pass"], 1),
                                                    fmt(m["false_objects_per_frame"], 2),
                                                    fmt(m["fps"], 0)), "-"])
    else:
        rows.append(["*real sensors, localization*", "*not measured yet*", "-"])
    return rows


def readme_with_table(path, rows):
    """The README's text with the marked table replaced by `rows`."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    a, b = text.find(README_BEGIN), text.find(README_END)
    if a < 0 or b < a:
        sys.exit("results.py: error: %s: no '%s' ... '%s' markers" % (path, README_BEGIN,
                                                                   README_END))
    block = README_BEGIN + "\n" + table(["what", "Vitruvian", "thesis"], rows) + "\n"
    return text[:a] + block + text[b:]


def write_or_check(path, text, check):
    """Writes `text` to `path`; with `check`, only says whether the file holds it."""
    if not check:
        write_atomic(path, text)
        print("results.py: wrote " + os.path.relpath(path))
        return True
    try:
        with open(path, encoding="utf-8") as f:
            same = f.read() == text
    except OSError:
        same = False
    if not same:
        print("results.py: %s is not what the benchmarks' JSON gives: run scripts/results.py"
              % os.path.relpath(path), file=sys.stderr)
    return same


# --------------------------------------------------------------------------


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--json-dir", default=os.path.join(ROOT, "docs", "bench"),
                   help="folder of the benchmarks' JSON (default: docs/bench)")
    p.add_argument("--work", default=os.path.join(ROOT, "vitruvian-out", "results"),
                   help="with --run: the benchmarks' --out folders (default: "
                        "vitruvian-out/results)")
    p.add_argument("--run", action="store_true", help="run the benchmarks first")
    p.add_argument("--only", nargs="*", choices=["optim", "track", "localize", "real", "real_thesis", "localize_real",
                            "speed"],
                   help="with --run: only these benchmarks (the others' JSON is kept)")
    p.add_argument("--quick", action="store_true", help="with --run: each benchmark's --quick")
    p.add_argument("--speed-runs", type=int, default=5,
                   help="with --run: time the tracker's presets this many more times and keep "
                        "the best (0: only bench track's own timing; default 5)")
    p.add_argument("--bin", default=os.path.join(ROOT, "build", "release", "apps", "vitruvian",
                                                 "vitruvian"), help="the vitruvian binary")
    p.add_argument("--optim-args", default="", help="further options of bench optim")
    p.add_argument("--track-args", default="", help="further options of bench track")
    p.add_argument("--localize-args", default="", help="further options of bench localize")
    p.add_argument("--real-args", default="", help="further options of bench real")
    p.add_argument("--out", default=os.path.join(ROOT, "docs", "results.md"))
    p.add_argument("--readme", default=os.path.join(ROOT, "README.md"),
                   help="README whose marked table is rewritten ('' : none)")
    p.add_argument("--check", action="store_true",
                   help="write nothing; exit 1 when results.md or the README's table differs "
                        "from what the JSON gives (a test runs this)")
    args = p.parse_args()
    if args.check and args.run:
        p.error("--check and --run exclude each other")
    args.json_dir, args.work = os.path.abspath(args.json_dir), os.path.abspath(args.work)
    if args.run:
        run_benchmarks(args)

    d = args.json_dir
    optim = load(os.path.join(d, "optim.json"))
    track = load(os.path.join(d, "track.json"))
    localize = load(os.path.join(d, "localize.json"))
    speed = load(os.path.join(d, "speed.json"))
    real = load(os.path.join(d, "real.json"))
    localize_real = load(os.path.join(d, "localize_real.json"))
    runs = load(os.path.join(d, "runs.json"))
    m = (runs or {}).get("machine") or machine()
    s = ["# Results\n",
         "<!-- Generated by scripts/results.py from the benchmarks' JSON; do not edit by hand. "
         "-->\n",
         "Every figure below comes from the JSON the `vitruvian bench` commands write; "
         "`scripts/results.py --run` measures them again and rewrites this file and the "
         "table in the README. What each benchmark does: [benchmarks.md](benchmarks.md).\n",
         "Machine: %s, %s hardware threads, %s. Timings depend "
         "on the machine and on what else runs on it (on a machine shared with other builds "
         "they vary by a factor of two or more: hence the best of several runs); accuracy "
         "figures do not (every run is seeded, and the thread count never changes a "
         "result).\n"
         % (m["cpu"], m["hardware_threads"], m["system"])]
    quick = [n for n, r in (runs or {}).get("runs", {}).items() if "--quick" in r["command"]]
    if quick:
        s.append("**Reduced runs:** %s ran with `--quick` (fewer sequences, frames, seeds and "
                 "repetitions than the full benchmark); their figures have a wider spread.\n"
                 % ", ".join("`bench %s`" % n for n in quick))
    s += optim_section(optim, runs, d)
    s += track_section(track, runs, d, speed)
    s += localize_section(localize, runs)
    s += real_section(real, runs)
    s += real_thesis_section(load(os.path.join(d, "real_thesis.json")), runs)
    s += localize_real_section(localize_real, runs)
    s += extra_sections(d)
    if not args.check:
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    ok = write_or_check(args.out, "\n".join(s).rstrip() + "\n", args.check)
    if args.readme:
        rows = readme_rows(optim, track, localize, speed, os.path.join(d, "extra"), real,
                           localize_real, load(os.path.join(d, "real_thesis.json")))
        ok = write_or_check(args.readme, readme_with_table(args.readme, rows), args.check) and ok
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
