"""The exports (ONNX, the numpy-only predictor, the C header) compute what ``model.predict`` does."""

import pathlib
import shutil
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

from sb3_rkhs import RKHSSAC, PaperRKHSActorCritic, RKHSActorCritic
from sb3_rkhs.comparators import ExpFamilyRKHSActorCritic, ParametricActorCritic
from sb3_rkhs.export import PolicyForm, export_policy, policy_form
from sb3_rkhs.kernels import pairwise_kernel

ort = pytest.importorskip("onnxruntime")

#: each learner, trained briefly on Pendulum-v1 (3-D states, a 1-D action in [-2, 2])
LEARNERS = {
    "rkhs_ac": (RKHSActorCritic, "RKHSPolicy", {}, 2000),
    "rkhs_ac_matern": (RKHSActorCritic, "RKHSPolicy", {"policy_kwargs": {"kernel": "matern32"}}, 1000),
    "rkhs2": (PaperRKHSActorCritic, "RKHSPolicy", {}, 2000),
    "para": (ParametricActorCritic, "ParametricPolicy", {"policy_kwargs": {"kernel": "laplacian"}}, 2000),
    "rkhs1": (ExpFamilyRKHSActorCritic, "ExpFamilyPolicy", {}, 1000),
    "rkhs_sac": (RKHSSAC, "RKHSSACPolicy", {"learning_starts": 100}, 300),
}


def task_states(env_id: str, n: int = 1000, seed: int = 0) -> np.ndarray:
    """n states visited by random actions on the task."""
    env = gym.make(env_id)
    env.action_space.seed(seed)
    states, (obs, _) = [], env.reset(seed=seed)
    while len(states) < n:
        states.append(obs)
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            obs, _ = env.reset()
    return np.array(states, dtype=np.float64)


@pytest.fixture(scope="module")
def states() -> np.ndarray:
    return task_states("Pendulum-v1")


@pytest.fixture(scope="module", params=sorted(LEARNERS))
def trained(request):
    cls, policy, kwargs, steps = LEARNERS[request.param]
    model = cls(policy, "Pendulum-v1", seed=0, **kwargs)
    model.learn(steps)
    return request.param, model


def reference(model, states: np.ndarray) -> np.ndarray:
    return np.asarray(model.predict(states, deterministic=True)[0], dtype=np.float64)


def test_the_form_is_the_policy(trained, states):
    name, model = trained
    form = policy_form(model)
    assert form.n_centres > 0, "the short run should have built kernel centres"
    np.testing.assert_allclose(form.predict(states), reference(model, states), rtol=0, atol=1e-5)
    assert len(np.unique(reference(model, states))) > 1, "a constant policy would not test much"


@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_onnx_matches_predict(trained, states, precision, tmp_path):
    name, model = trained
    (path,) = model.policy.export(tmp_path / "policy", format="onnx", precision=precision)
    assert path.suffix == ".onnx"
    session = ort.InferenceSession(str(path))
    assert session.get_inputs()[0].shape == ["batch", 3]
    actions = session.run(None, {"observation": states.astype(precision)})[0]
    single = session.run(None, {"observation": states[:1].astype(precision)})[0]
    assert actions.dtype == np.dtype(precision) and actions.shape == (states.shape[0], 1)
    ref = reference(model, states)
    np.testing.assert_allclose(single[0], actions[0], rtol=1e-6, atol=1e-6)
    if precision == "float64":
        assert np.max(np.abs(actions - ref)) <= 1e-5
    elif name == "rkhs1":  # a grid action: float32 may break a near-tie of two grid values differently
        assert np.mean(np.all(actions == ref, axis=1)) >= 0.99
    else:
        assert np.max(np.abs(actions - ref) / np.maximum(1.0, np.abs(ref))) <= 1e-4


def test_numpy_predictor_runs_without_the_package(trained, states, tmp_path):
    name, model = trained
    npz, predictor = model.policy.export(tmp_path / "policy", format="numpy")
    assert npz.name == "policy.npz" and predictor.name == "kernel_policy.py"
    np.save(tmp_path / "states.npy", states)
    script = (
        "import sys\nsys.path.insert(0, '.')\nimport numpy as np\n"
        "from kernel_policy import KernelPolicy\n"
        "policy = KernelPolicy('policy.npz')\n"
        "np.save('actions.npy', policy.predict(np.load('states.npy')))\n"
        "np.save('one.npy', policy.predict(np.load('states.npy')[0]))\n"
        "loaded = {m.split('.')[0] for m in sys.modules}\n"
        "assert not loaded & {'sb3_rkhs', 'torch', 'scipy', 'gymnasium'}, sorted(loaded)\n"
    )
    subprocess.run([sys.executable, "-I", "-c", script], cwd=tmp_path, check=True)
    ref = reference(model, states)
    assert np.max(np.abs(np.load(tmp_path / "actions.npy") - ref)) <= 1e-5
    np.testing.assert_allclose(
        np.load(tmp_path / "one.npy"), np.load(tmp_path / "actions.npy")[0], rtol=1e-12, atol=1e-12
    )


C_MAIN = r"""
#include <stdio.h>
#include "policy.h"
int main(void) {
    kp_real observation[KP_OBS_DIM], action[KP_ACTION_DIM];
    double value;
    int j;
    for (;;) {
        for (j = 0; j < KP_OBS_DIM; ++j) {
            if (scanf("%lf", &value) != 1) return 0;
            observation[j] = (kp_real)value;
        }
        kernel_policy_act(observation, action);
        for (j = 0; j < KP_ACTION_DIM; ++j) printf("%.17g ", (double)action[j]);
        printf("\n");
    }
}
"""


@pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None, reason="no C compiler")
@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_c_header_compiles_and_matches_predict(trained, states, precision, tmp_path):
    name, model = trained
    (header,) = model.policy.export(tmp_path / "policy", format="c", precision=precision)
    assert header.name == "policy.h"
    (tmp_path / "main.c").write_text(C_MAIN)
    compiler = shutil.which("cc") or shutil.which("gcc")
    subprocess.run(
        [compiler, "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "main.c", "-o", "policy", "-lm"],
        cwd=tmp_path, check=True,
    )  # fmt: skip
    text = "\n".join(" ".join(f"{v:.17g}" for v in row) for row in states)
    run = subprocess.run([str(tmp_path / "policy")], input=text, capture_output=True, text=True, check=True)
    actions = np.array([[float(v) for v in line.split()] for line in run.stdout.strip().splitlines()])
    ref = reference(model, states)
    assert actions.shape == ref.shape
    if precision == "float64":
        assert np.max(np.abs(actions - ref)) <= 1e-5
    elif name == "rkhs1":
        assert np.mean(np.all(actions == ref, axis=1)) >= 0.99
    else:
        assert np.max(np.abs(actions - ref) / np.maximum(1.0, np.abs(ref))) <= 1e-4


# ----------------------------------------------------------------- the form against brute force


def random_form(kernel: str, head: str, rng: np.random.Generator, linear: bool = True) -> PolicyForm:
    d, n, m = 4, 7, 2
    k = 5 if head == "argmax" else m
    return PolicyForm(
        kernel, rng.uniform(0.5, 2.0, d), rng.normal(size=(n, d)), rng.normal(size=(n, k)), rng.normal(size=k), head,
        np.array([-1.0, 0.0]), np.array([1.0, 3.0]),
        linear_weights=rng.normal(size=(d + 1, k)) if linear else np.zeros((0, k)),
        feature_mean=rng.normal(size=d), feature_std=rng.uniform(0.5, 2.0, d), clip=1.5,
        grid=rng.uniform(-1, 1, size=(k, m)) if head == "argmax" else None,
    )  # fmt: skip


def brute_force(form: PolicyForm, states: np.ndarray) -> np.ndarray:
    """The form's action by the package's own kernels (scipy's cdist) and a loop over the states."""
    actions = []
    for s in states:
        out = form.offset.copy()
        if form.n_centres:
            out += pairwise_kernel(form.kernel, s[None], form.centres, form.bandwidth)[0] @ form.weights
        if form.has_linear:
            z = np.clip((s - form.feature_mean) / form.feature_std, -form.clip, form.clip)
            out += np.append(z, 1.0) @ form.linear_weights
        if form.head == "clip":
            actions.append(np.minimum(np.maximum(out, form.low), form.high))
        elif form.head == "tanh":
            actions.append(form.low + (form.high - form.low) * (np.tanh(out) + 1) / 2)
        else:
            actions.append(form.grid[int(np.argmax(out))])
    return np.array(actions)


@pytest.mark.parametrize("kernel", ["rbf", "laplacian", "matern32"])
@pytest.mark.parametrize("head", ["clip", "tanh", "argmax"])
def test_every_kernel_and_head_in_every_format(kernel, head, tmp_path):
    rng = np.random.default_rng(0)
    form = random_form(kernel, head, rng)
    states = rng.normal(scale=2.0, size=(300, 4))
    expected = brute_force(form, states)
    np.testing.assert_allclose(form.predict(states), expected, rtol=1e-12, atol=1e-12)

    class Holder:
        def export_form(self) -> PolicyForm:
            return form

    (onnx_path,) = export_policy(Holder(), tmp_path / "p", "onnx", precision="float64")
    session = ort.InferenceSession(str(onnx_path))
    np.testing.assert_allclose(session.run(None, {"observation": states})[0], expected, rtol=1e-12, atol=1e-12)
    if shutil.which("cc") or shutil.which("gcc"):
        export_policy(Holder(), tmp_path / "policy", "c")
        (tmp_path / "main.c").write_text(C_MAIN)
        compiler = shutil.which("cc") or shutil.which("gcc")
        subprocess.run(
            [compiler, "-std=c99", "-Wall", "-Wextra", "-Werror", "main.c", "-o", "p", "-lm"], cwd=tmp_path, check=True
        )
        text = "\n".join(" ".join(f"{v:.17g}" for v in row) for row in states)
        out = subprocess.run([str(tmp_path / "p")], input=text, capture_output=True, text=True, check=True).stdout
        np.testing.assert_allclose(
            np.array([[float(v) for v in line.split()] for line in out.strip().splitlines()]),
            expected,
            rtol=1e-12,
            atol=1e-12,
        )


def test_a_policy_without_centres_exports_its_constant_action(tmp_path):
    model = RKHSActorCritic("RKHSPolicy", "Pendulum-v1", seed=0)  # untrained: the mean is the box centre, 0
    form = policy_form(model)
    assert form.n_centres == 0 and not form.has_linear
    (path,) = export_policy(model, tmp_path / "p.onnx", "onnx", precision="float64")
    out = ort.InferenceSession(str(path)).run(None, {"observation": np.ones((4, 3))})[0]
    np.testing.assert_array_equal(out, np.zeros((4, 1)))


def test_bad_export_requests(tmp_path):
    model = RKHSActorCritic("RKHSPolicy", "Pendulum-v1", seed=0)
    with pytest.raises(ValueError, match="unknown export format 'tflite'"):
        model.policy.export(tmp_path / "p", format="tflite")
    with pytest.raises(ValueError, match="precision must be one of"):
        model.policy.export(tmp_path / "p", precision="float16")
    with pytest.raises(ValueError, match="numpy export is float64 only"):
        model.policy.export(tmp_path / "p", format="numpy", precision="float32")
    from stable_baselines3 import PPO

    with pytest.raises(TypeError, match="ActorCriticPolicy cannot be exported"):
        export_policy(PPO("MlpPolicy", "Pendulum-v1"), tmp_path / "p")
    with pytest.raises(ValueError, match="bandwidth must be finite with shape"):
        PolicyForm("rbf", np.ones(2), np.zeros((1, 3)), np.zeros((1, 1)), np.zeros(1), "clip", -np.ones(1), np.ones(1))
    with pytest.raises(ValueError, match="unknown head"):
        PolicyForm("rbf", np.ones(3), np.zeros((1, 3)), np.zeros((1, 1)), np.zeros(1), "relu", -np.ones(1), np.ones(1))


def test_the_numpy_predictor_refuses_bad_input(tmp_path):
    import importlib.util

    model = RKHSActorCritic("RKHSPolicy", "Pendulum-v1", seed=0)
    npz, predictor = model.policy.export(tmp_path / "p", format="numpy")
    spec = importlib.util.spec_from_file_location("kernel_policy_copy", predictor)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    policy = module.KernelPolicy(str(npz))
    with pytest.raises(ValueError, match=r"expected \(3,\) or \(n, 3\)"):
        policy.predict(np.zeros(4))
    with pytest.raises(ValueError, match="NaN or inf"):
        policy.predict(np.array([0.0, np.nan, 1.0]))
    np.savez(tmp_path / "old.npz", format_version=np.array(0))
    with pytest.raises(ValueError, match="format version 0"):
        module.KernelPolicy(str(tmp_path / "old.npz"))
    lines = pathlib.Path(predictor).read_text().splitlines()
    assert [line for line in lines if line.startswith(("import ", "from "))] == ["import numpy as np"]
