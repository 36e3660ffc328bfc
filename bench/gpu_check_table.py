#!/usr/bin/env python3
"""The benchmark half of scripts/gpu_check.sh's table: one markdown row per `cogstereo bench
model --json` file given, in the order given. Standard library only, so it runs on any Python 3.

  python3 bench/gpu_check_table.py OUT/bench-*.json
"""
import json
import sys


def mib(count):
    return f"{count / 2**20:.0f}"


def row(path):
    with open(path) as f:
        b = json.load(f)
    s, lat, mem = b["settings"], b["latency_ms"], b["memory_bytes"]
    # fp16 on a GPU with shaderFloat16 computes its convolutions in fp16 too (fp16_arithmetic).
    precision = s["precision"] + (" (fp16 arithmetic)" if b.get("fp16_arithmetic") else "")
    return (f"| {b['model']} | {s['height']}x{s['width']} | {precision} | {lat['median']:.1f} | "
            f"{lat['min']:.1f}-{lat['max']:.1f} | {b['compile_ms']['cold'] / 1000:.2f} | "
            f"{b['compile_ms']['warm'] / 1000:.2f} | {mib(mem['weights'])} + {mib(mem['activations'])} |")


def main(paths):
    if not paths:
        print("gpu_check_table: no benchmark JSON files given", file=sys.stderr)
        return 2
    print("| model | size | precision | median ms | min-max ms | compile cold s | warm s | weights + activations MiB |")
    print("|---|---|---|---:|---:|---:|---:|---:|")
    for path in paths:
        try:
            print(row(path))
        except (OSError, ValueError, KeyError) as error:
            print(f"| {path} | unreadable: {error} | | | | | | |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
