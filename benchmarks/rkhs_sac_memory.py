"""RKHSSAC's memory over a long run: the actor's dictionary stays within its budget and the process's
resident memory, less what the replay buffer has filled, stays flat.

The replay buffer is allocated up front (``buffer_size`` rows) but the kernel commits its pages only
as they are written, so the buffer's share of the resident set grows by one row per env step until
it is full. This script samples the resident set size (``/proc/self/statm``) every ``--every`` env
steps, subtracts the bytes of the rows written so far, and reports the spread of what is left from
the moment the dictionary is full (before that the actor's factor and caches are still growing, by
design). The target: that spread within ±50 MiB, and the dictionary never above ``max_centres``.

    python benchmarks/rkhs_sac_memory.py --env Pendulum-v1 --timesteps 300000
    python benchmarks/rkhs_sac_memory.py --env Pendulum-v1 --timesteps 20000 --every 2000

Pure RKHSSAC defaults (one BLAS and one torch thread, as the sweep runner uses); a run of 300k
steps takes about 80 minutes of a core when the machine is otherwise idle, and much longer beside
other processes. Each sample is printed (and flushed) as it is taken, so a run that is stopped early
still leaves its curve.
"""

import argparse
import os
import time

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback

from sb3_rkhs import RKHSSAC

#: the target: resident memory beyond the replay buffer's filled rows stays within ± this, in MiB
TARGET_MIB = 50.0
_PAGE = os.sysconf("SC_PAGE_SIZE")


def resident_bytes() -> int:
    """The resident set size of this process, in bytes (Linux ``/proc/self/statm``)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * _PAGE


def buffer_filled_bytes(model: RKHSSAC) -> int:
    """The bytes of the replay buffer's rows written so far (all of them once it is full)."""
    buffer = model.replay_buffer
    assert buffer is not None
    rows = buffer.buffer_size if buffer.full else buffer.pos
    arrays = [v for v in vars(buffer).values() if isinstance(v, np.ndarray) and v.shape[:1] == (buffer.buffer_size,)]
    return sum(int(a.nbytes) // buffer.buffer_size * rows for a in arrays)


class MemoryProbe(BaseCallback):
    """Records (env steps, dictionary size, resident MiB, resident MiB less the buffer's rows).

    :param every: env steps between samples
    :param verbose: 1 to print each sample as it is taken
    """

    def __init__(self, every: int, verbose: int = 0) -> None:
        super().__init__(verbose)
        self.every = every
        self.rows: list[tuple[int, int, float, float]] = []

    def _sample(self) -> None:
        model = self.model
        assert isinstance(model, RKHSSAC)
        rss = resident_bytes() / 2**20
        row = (model.num_timesteps, model.actor.n_centres, rss, rss - buffer_filled_bytes(model) / 2**20)
        self.rows.append(row)
        if self.verbose:
            print(
                f"sample: {row[0]:,} env steps, {row[1]} centres, resident {row[2]:.1f} MiB, "
                f"less the buffer's rows {row[3]:.1f} MiB",
                flush=True,
            )

    def _on_training_start(self) -> None:
        self._sample()

    def _on_step(self) -> bool:
        if self.num_timesteps % self.every == 0:
            self._sample()
        return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="Pendulum-v1")
    parser.add_argument("--timesteps", type=int, default=300_000)
    parser.add_argument("--every", type=int, default=10_000, help="env steps between samples")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    if args.every < 1 or args.timesteps < args.every:
        parser.error(f"need 1 <= --every <= --timesteps, got --every {args.every} --timesteps {args.timesteps}")

    torch.set_num_threads(1)
    model = RKHSSAC("RKHSSACPolicy", args.env, seed=args.seed)
    probe = MemoryProbe(args.every, verbose=1)
    start = time.perf_counter()
    model.learn(args.timesteps, callback=probe)
    seconds = time.perf_counter() - start
    print(f"{args.env}, RKHSSAC defaults, seed {args.seed}: {model.num_timesteps:,} env steps in {seconds:.0f} s")
    print("| env steps | centres | resident MiB | less the buffer's rows, MiB |")
    print("|---:|---:|---:|---:|")
    for steps, centres, rss, net in probe.rows:
        print(f"| {steps:,} | {centres} | {rss:.1f} | {net:.1f} |")
    most = max(c for _, c, _, _ in probe.rows)
    budget = model.max_centres
    print(f"dictionary: at most {most} centres (budget {budget}): {'PASS' if most <= budget else 'FAIL'}")
    full = [net for _, c, _, net in probe.rows if c >= budget]
    if len(full) < 2:
        print("the dictionary was full at fewer than two samples: run longer to judge the resident memory")
        return
    spread = max(full) - min(full)
    verdict = "PASS" if spread <= 2 * TARGET_MIB else "FAIL"
    print(
        f"resident memory less the buffer's rows, from the first sample with a full dictionary: "
        f"{min(full):.1f} to {max(full):.1f} MiB, a spread of {spread:.1f} MiB (target ±{TARGET_MIB:.0f}): {verdict}"
    )


if __name__ == "__main__":
    main()
