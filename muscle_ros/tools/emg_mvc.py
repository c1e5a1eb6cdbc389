"""muscle_emg_mvc: per-channel MVC values from recorded MVC trials, written into emg_node's
parameter file.

    muscle_emg_mvc --params config/emg_example.yaml --output subject01_emg.yaml TRIAL [TRIAL ...]

Each TRIAL is a CSV file (a header row naming the columns: the channels, by their channel_names,
and optionally `time`; one sample a row at sample_rate) or a bag (an emg_node recording, or any
bag with the EMG on --topic as --input-type). Each trial runs through the same causal chain as
emg_node (the parameters' filters, from the trial's first sample); a channel's MVC is the peak of
its envelope over all trials, after the first --skip seconds of each (the filters' start-up). A
channel in no trial keeps its value. The output is the parameter file with channels.<name>.mvc
replaced; everything else is kept.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import yaml

from muscle_ros.bag.reader import BagError, BagReader
from muscle_ros.core.params import ParameterError
from muscle_ros.emg.engine import EmgEngine
from muscle_ros.bag.emg_messages import feed
from muscle_ros.runtime.emg_node_parameters import settings_and_config
from muscle_ros.tools.emg_replay import EMG_ROLE, recorded_parameters

BLOCK = 100  # CSV rows per block through the chain


def _peaks(engine: EmgEngine, blocks, skip_samples: int) -> np.ndarray:
    """Feed blocks (callables feeding one message each) and return each channel's envelope peak
    after skip_samples (NaN where nothing came after it)."""
    peak = np.full(len(engine.config.channel_names), -np.inf)
    for feed_one in blocks:
        before = engine.chain.samples
        feed_one()
        rows = engine.chain.envelopes
        if len(rows) and before >= skip_samples:
            peak = np.maximum(peak, rows.max(axis=0))
    return np.where(np.isfinite(peak), peak, np.nan)


def csv_peaks(path: Path, settings, config, skip_samples: int) -> tuple[np.ndarray, list]:
    """(peak per channel, channels present) of a CSV trial."""
    header = path.read_text().splitlines()[0].split(",")
    header = [h.strip() for h in header]
    columns = [header.index(c) if c in header else -1 for c in config.channel_names]
    present = [c for c, i in zip(config.channel_names, columns) if i >= 0]
    if not present:
        raise ValueError(f"{path}: no column named after a channel {list(config.channel_names)}")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if "time" in header and len(data) > 1:
        fs = 1.0 / np.median(np.diff(data[:, header.index("time")]))
        if abs(fs / config.sample_rate - 1) > 0.01:
            raise ValueError(f"{path}: sampled at {fs:.6g} Hz, the parameters say sample_rate = {config.sample_rate:g} Hz")
    x = np.column_stack([data[:, i] if i >= 0 else np.zeros(len(data)) for i in columns])
    engine = EmgEngine(config, settings["input_timeout"])
    blocks = [lambda b=x[i:i + BLOCK]: engine.on_block(b, 0, 0) for i in range(0, len(x), BLOCK)]
    return _peaks(engine, blocks, skip_samples), present


def bag_peaks(path: Path, settings, config, skip_samples: int, topic=None, input_type=None) -> tuple[np.ndarray, list]:
    """(peak per channel, channels present) of a bag trial: an emg_node recording's EMG topic and
    type unless `topic` / `input_type` are given."""
    with BagReader(path) as reader:
        if topic is None or input_type is None:
            recorded, topics = recorded_parameters(reader)
            topic = topic or topics[EMG_ROLE]
            input_type = input_type or settings_and_config(recorded)[0]["input_type"]
        engine = EmgEngine(config, settings["input_timeout"])
        messages = list(reader.messages(topics=[topic]))
    if not messages:
        raise ValueError(f"{path}: no messages on {topic}")
    blocks = [lambda m=m: feed(engine, input_type, m.data, m.log_time_ns) for m in messages]
    peaks = _peaks(engine, blocks, skip_samples)
    if engine.counts:
        print(f"{path}: messages not used: {dict(engine.counts)}", file=sys.stderr)
    return peaks, list(config.channel_names)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="muscle_emg_mvc", description=__doc__.splitlines()[0])
    ap.add_argument("trials", nargs="+", help="CSV files or bags of MVC trials")
    ap.add_argument("--params", required=True, help="emg_node's parameter file (filters, channels)")
    ap.add_argument("--output", required=True, help="parameter file to write (may be --params)")
    ap.add_argument("--skip", type=float, default=0.5, help="seconds at the start of each trial not searched [s] (default 0.5)")
    ap.add_argument("--topic", help="EMG topic of a bag that is not an emg_node recording")
    ap.add_argument("--input-type", help="its message type: float32_multiarray, float64_multiarray or joint_state")
    args = ap.parse_args(argv)
    try:
        doc = yaml.safe_load(Path(args.params).read_text())
        node_key = next(k for k, v in doc.items() if isinstance(v, dict) and "ros__parameters" in v)
        params = doc[node_key]["ros__parameters"]
        settings, config = settings_and_config(params)
        skip = int(round(args.skip * config.sample_rate))
        best = np.full(len(config.channel_names), np.nan)
        source = [""] * len(best)
        for trial in map(Path, args.trials):
            if trial.suffix == ".csv":
                peaks, present = csv_peaks(trial, settings, config, skip)
            else:
                peaks, present = bag_peaks(trial, settings, config, skip, args.topic, args.input_type)
            for i, c in enumerate(config.channel_names):
                if c in present and np.isfinite(peaks[i]) and not peaks[i] <= best[i]:
                    best[i], source[i] = peaks[i], trial.name
    except (OSError, ValueError, KeyError, StopIteration, ParameterError, BagError) as e:
        print(f"muscle_emg_mvc: {e}", file=sys.stderr)
        return 2
    channels = params.setdefault("channels", {})
    for i, c in enumerate(config.channel_names):
        if np.isfinite(best[i]) and best[i] > 0:
            channels.setdefault(c, {})["mvc"] = float(best[i])
            print(f"{c}: mvc = {best[i]:.6g} (peak of the envelope in {source[i]})")
        else:
            print(f"{c}: in no trial (or silent), mvc kept at {config.mvc[i]:g}", file=sys.stderr)
    Path(args.output).write_text(yaml.safe_dump(doc, sort_keys=False))
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
