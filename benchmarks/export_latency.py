"""Size and single-state latency of exported kernel policies against SB3's MLPs exported with torch.onnx.

For each task, a kernel policy is trained and exported (ONNX float32, the numpy-only predictor,
the C header), and SB3's policy network of the same task is exported with ``torch.onnx.export``
(PPO's default MlpPolicy, 64×64; SAC's default actor, 256×256). Printed per policy: the number of
kernel centres, the exported files' sizes, and the time to compute one deterministic action from
one observation (best of 5 rounds of 2000 calls; onnxruntime with one thread, like the other
runtimes here), by: the package's ``model.predict``, onnxruntime on the exported graph, the
exported numpy predictor, and the exported C function (compiled with ``cc -O2`` when a C compiler
is present). The MLPs' latency and size do not depend on their training, so they are exported
untrained; the kernel policies' do (the number of centres), so they are trained:

- ``rkhs_ac``: RKHSActorCritic, defaults, ``--timesteps`` env steps;
- ``rkhs_sac``: RKHSSAC with its dictionary filled to its budget of 500 centres (``centre_interval=1``,
  so that 600 gradient steps fill it; its latency depends on the dictionary's size, not on how
  well it is trained).

    python benchmarks/export_latency.py [--envs Pendulum-v1,HalfCheetah-v5] [--timesteps 20000]
"""

import argparse
import importlib.util
import pathlib
import shutil
import subprocess
import tempfile

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3 import PPO, SAC

from sb3_rkhs import RKHSSAC, RKHSActorCritic
from sb3_rkhs.experiments.timing import best_time

C_TIMER = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "policy.h"
int main(void) {
    kp_real observation[KP_OBS_DIM], action[KP_ACTION_DIM];
    volatile kp_real sink = 0;
    struct timespec start, end;
    double best = 1e30;
    int round, call, j;
    for (j = 0; j < KP_OBS_DIM; ++j) observation[j] = (kp_real)(0.1 * j);
    for (round = 0; round < 5; ++round) {
        clock_gettime(CLOCK_MONOTONIC, &start);
        for (call = 0; call < 2000; ++call) {
            observation[0] += (kp_real)1e-9;
            kernel_policy_act(observation, action);
            sink += action[0];
        }
        clock_gettime(CLOCK_MONOTONIC, &end);
        double seconds = (end.tv_sec - start.tv_sec) + 1e-9 * (end.tv_nsec - start.tv_nsec);
        if (seconds / 2000 < best) best = seconds / 2000;
    }
    printf("%.9g\n", best);
    return 0;
}
"""


class OnnxableActor(th.nn.Module):
    """SB3's policy network, deterministic, as a module of the observation alone (SB3's export recipe)."""

    def __init__(self, policy: th.nn.Module) -> None:
        super().__init__()
        self.policy = policy

    def forward(self, observation: th.Tensor) -> th.Tensor:
        return self.policy._predict(observation, deterministic=True)


def ort_session(path: pathlib.Path):
    import onnxruntime as ort

    options = ort.SessionOptions()
    options.intra_op_num_threads = options.inter_op_num_threads = 1
    return ort.InferenceSession(str(path), options)


def c_latency(header: pathlib.Path) -> float | None:
    """Seconds per call of the exported C function, or None without a C compiler."""
    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        return None
    folder = header.parent
    (folder / "timer.c").write_text(C_TIMER)
    shutil.copyfile(header, folder / "policy.h")
    subprocess.run([compiler, "-std=c99", "-O2", "timer.c", "-o", "timer", "-lm"], cwd=folder, check=True)
    return float(subprocess.run([str(folder / "timer")], capture_output=True, text=True, check=True).stdout)


def measure_kernel(name: str, model, obs: np.ndarray, folder: pathlib.Path) -> dict:
    (onnx_path,) = model.policy.export(folder / f"{name}", format="onnx", precision="float32")
    npz, predictor = model.policy.export(folder / f"{name}", format="numpy")
    (header,) = model.policy.export(folder / f"{name}", format="c")
    spec = importlib.util.spec_from_file_location(f"kernel_policy_{name}", predictor)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    standalone = module.KernelPolicy(str(npz))
    session = ort_session(onnx_path)
    x32 = obs[None].astype(np.float32)
    return {
        "policy": name,
        "centres": model.policy.export_form().n_centres,
        "onnx KiB": onnx_path.stat().st_size / 1024,
        "npz KiB": npz.stat().st_size / 1024,
        "C header KiB": header.stat().st_size / 1024,
        "predict µs": 1e6 * best_time(lambda: model.predict(obs, deterministic=True), 5, 2000),
        "onnxruntime µs": 1e6 * best_time(lambda: session.run(None, {"observation": x32}), 5, 2000),
        "numpy predictor µs": 1e6 * best_time(lambda: standalone.predict(obs), 5, 2000),
        "C µs": None if (t := c_latency(header)) is None else 1e6 * t,
    }


def measure_mlp(name: str, model, obs: np.ndarray, folder: pathlib.Path) -> dict:
    path = folder / f"{name}.onnx"
    module = OnnxableActor(model.policy if isinstance(model, PPO) else model.policy.actor)
    th.onnx.export(
        module, th.as_tensor(obs[None], dtype=th.float32), str(path), opset_version=17,
        input_names=["observation"], output_names=["action"], dynamic_axes={"observation": {0: "batch"}},
        dynamo=False,
    )  # fmt: skip
    session = ort_session(path)
    x32 = obs[None].astype(np.float32)
    th.set_num_threads(1)
    return {
        "policy": name,
        "centres": None,
        "onnx KiB": path.stat().st_size / 1024,
        "npz KiB": None,
        "C header KiB": None,
        "predict µs": 1e6 * best_time(lambda: model.predict(obs, deterministic=True), 5, 2000),
        "onnxruntime µs": 1e6 * best_time(lambda: session.run(None, {"observation": x32}), 5, 2000),
        "numpy predictor µs": None,
        "C µs": None,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--envs", default="Pendulum-v1,HalfCheetah-v5", help="comma-separated Gymnasium ids")
    parser.add_argument("--timesteps", type=int, default=20_000, help="RKHSActorCritic's training budget")
    args = parser.parse_args()
    th.set_num_threads(1)
    folder = pathlib.Path(tempfile.mkdtemp(prefix="export_latency_"))
    columns = ["policy", "centres", "onnx KiB", "npz KiB", "C header KiB", "predict µs", "onnxruntime µs",
               "numpy predictor µs", "C µs"]  # fmt: skip
    for env_id in args.envs.split(","):
        env = gym.make(env_id)
        obs, _ = env.reset(seed=0)
        obs = np.asarray(obs, dtype=np.float64)
        rows = []
        rkhs = RKHSActorCritic("RKHSPolicy", env_id, seed=0)
        rkhs.learn(args.timesteps)
        rows.append(measure_kernel("rkhs_ac", rkhs, obs, folder))
        rows.append(measure_mlp("PPO MlpPolicy (64, 64)", PPO("MlpPolicy", env_id, seed=0, device="cpu"), obs, folder))
        sac_kernel = RKHSSAC("RKHSSACPolicy", env_id, seed=0, centre_interval=1, learning_starts=100)
        sac_kernel.learn(700)
        rows.append(measure_kernel("rkhs_sac", sac_kernel, obs, folder))
        rows.append(measure_mlp("SAC actor (256, 256)", SAC("MlpPolicy", env_id, seed=0, device="cpu"), obs, folder))
        dims = f"d = {obs.shape[0]}, m = {env.action_space.shape[0]}"
        print(f"\n{env_id} ({dims}); rkhs_ac trained {args.timesteps} steps\n")
        print("| " + " | ".join(columns) + " |")
        print("|" + "---|" * len(columns))
        for row in rows:
            cells = [row[c] if isinstance(row[c], str) else "–" if row[c] is None else f"{row[c]:.4g}" for c in columns]
            print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
