#!/usr/bin/python3
"""The cost of calling the solvers from Python: Pipeline.solve (triangulate → orpsm) per frame,
timed around the Python call, against the C++ time of the same solves in the same run (the
stages' own wall times, measured inside the C++ call as `orpose run` measures them), and
bench_psm's orpsm figure on its synthetic scene for scale.

  cmake --build build --target orpose_python bench_psm
  PYTHONPATH=build/python /usr/bin/python3 benchmarks/python_overhead.py \
      [--data data/tc_like.h5] [--frames 200] [--repeats 3] [--fresh]
"""

import argparse
import os
import statistics
import subprocess
import time

import orpose

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", default=os.path.join(ROOT, "data", "tc_like.h5"))
    parser.add_argument("--frames", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--fresh", action="store_true",
                        help="copy each frame's heatmaps just before its solve (in cache, as "
                             "a network's output is in a training loop); default: all frames "
                             "read beforehand (out of cache)")
    parser.add_argument("--bench_psm", default=os.path.join(ROOT, "build", "bin", "bench_psm"))
    args = parser.parse_args()

    dataset = orpose.Dataset(args.data)
    frames = [dataset[k] for k in range(min(args.frames, len(dataset)))]  # read before timing
    pipeline = orpose.Pipeline.for_dataset("[{type: triangulate}, {type: orpsm}]", dataset)
    pipeline.solve(frames[0])  # warm-up: the solver's buffers
    timings = {"wall": ([], []), "CPU": ([], [])}  # (Python call, C++ solves) per frame
    for _ in range(args.repeats):
        for frame in frames:
            if args.fresh:
                frame = {**frame, "heatmaps": frame["heatmaps"].copy()}
            wall, cpu = time.perf_counter(), time.thread_time()
            result = pipeline.solve(frame)
            cpu = 1e3 * (time.thread_time() - cpu)
            wall = 1e3 * (time.perf_counter() - wall)
            for kind, python_ms, key in (("wall", wall, "time_ms"), ("CPU", cpu, "cpu_ms")):
                timings[kind][0].append(python_ms)
                timings[kind][1].append(sum(stage[key] for stage in result["stages"]))
    print(f"{len(frames)} frames × {args.repeats} of {args.data}, "
          f"{len(frames[0]['heatmaps'])} views, triangulate → orpsm, heatmaps "
          f"{'fresh (in cache)' if args.fresh else 'read beforehand (out of cache)'}")
    for kind, (python_ms, cpp_ms) in timings.items():
        overhead = [p - c for p, c in zip(python_ms, cpp_ms)]
        print(f"{kind:4s}: Pipeline.solve from Python {statistics.mean(python_ms):.3f} ms/frame, "
              f"the same solves in C++ {statistics.mean(cpp_ms):.3f} ms/frame; overhead "
              f"mean {1e3 * statistics.mean(overhead):.1f} µs, median "
              f"{1e3 * statistics.median(overhead):.1f} µs = "
              f"{100.0 * sum(overhead) / sum(cpp_ms):.2f} % of the C++ time")
    if os.path.exists(args.bench_psm):
        output = subprocess.run([args.bench_psm, "--benchmark_filter=BM_orpsm/bins:16$",
                                 "--benchmark_min_time=0.5"],
                                capture_output=True, text=True).stdout
        print("bench_psm (synthetic scene, same run):")
        print("\n".join(l for l in output.splitlines() if "orpsm" in l))


if __name__ == "__main__":
    main()
