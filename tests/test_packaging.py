"""How the package installs: ``sb3_rkhs.envs`` (no top-level ``envs``), the packaged zoo configs, the extras.

The repository keeps ``envs/`` and ``zoo_configs/`` at the top level; setup.cfg maps them to
``sb3_rkhs.envs`` and ``sb3_rkhs/zoo_configs``. The subprocess tests run with a working directory
outside the repository, as a user's project would.
"""

import configparser
import os
import shutil
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import pytest
import yaml

import sb3_rkhs
from sb3_rkhs.experiments import __main__ as experiments_main
from sb3_rkhs.experiments.configs import default_config_dir
from sb3_rkhs.zoo import with_default_config

ROOT = Path(__file__).resolve().parents[1]


def run_python(code: str, cwd: Path, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    """Run ``python -c CODE`` in ``cwd`` (which comes first on its ``sys.path``, as for any script there)."""
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], cwd=cwd, env=env, capture_output=True, text=True, timeout=300
    )


def setup_cfg() -> configparser.ConfigParser:
    config = configparser.ConfigParser()
    config.read(ROOT / "setup.cfg")
    return config


# ----------------------------------------------------------------------------- a user's own envs package
def test_a_users_envs_package_does_not_shadow_the_rkhs_envs(tmp_path):
    (tmp_path / "envs").mkdir()
    (tmp_path / "envs" / "__init__.py").write_text('OWNER = "the user"\n')
    result = run_python(
        """
        import gymnasium as gym
        import sb3_rkhs

        env = gym.make("rkhs/Toy-v0")
        assert type(env.unwrapped).__module__ == "sb3_rkhs.envs.toy", type(env.unwrapped)
        import envs
        assert envs.OWNER == "the user", envs  # still the user's own package
        print("ok")
        """,
        cwd=tmp_path,
    )
    assert result.returncode == 0 and result.stdout.strip() == "ok", result.stderr[-3000:]


def test_the_envs_load_once_under_one_name():
    result = run_python(
        """
        import sys
        import gymnasium as gym
        import sb3_rkhs
        for env_id in sb3_rkhs.envs.ENV_SPECS:
            gym.make(env_id).close()
        print(sorted(name for name in sys.modules if name == "envs" or name.startswith("envs.")))
        """,
        cwd=ROOT,  # where a top-level envs/ folder is importable: nothing may import it by that name
    )
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.strip() == "[]"


def test_a_source_tree_without_install_says_how_to_install(tmp_path):
    shutil.copytree(ROOT / "sb3_rkhs", tmp_path / "sb3_rkhs", ignore=shutil.ignore_patterns("__pycache__"))
    result = subprocess.run(  # -S: no site-packages, so no install of the package either
        [sys.executable, "-S", "-c", "import sb3_rkhs"], cwd=tmp_path, capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 1
    assert "has no envs subpackage" in result.stderr and "pip install -e ." in result.stderr


# ----------------------------------------------------------------------------- setup.cfg
def test_setup_cfg_lists_every_subpackage():
    """``packages`` is an explicit list (``find:`` cannot map envs/ into sb3_rkhs): it must not miss one."""
    listed = set(setup_cfg()["options"]["packages"].split())
    on_disk = {".".join(init.parent.relative_to(ROOT).parts) for init in (ROOT / "sb3_rkhs").rglob("__init__.py")}
    assert on_disk <= listed, f"add to setup.cfg [options] packages: {sorted(on_disk - listed)}"
    mapped = {line.split("=")[0].strip() for line in setup_cfg()["options"]["package_dir"].strip().splitlines()}
    assert listed == on_disk | mapped


def test_every_import_of_the_package_is_declared():
    requires = setup_cfg()["options"]["install_requires"].lower()
    for name in ("stable-baselines3", "torch", "gymnasium", "numpy", "scipy", "pyyaml", "tensorboard", "threadpoolctl"):
        assert name in requires
    extras = setup_cfg()["options.extras_require"]
    assert "rl_zoo3" in extras["zoo"] and "matplotlib" in extras["plots"]
    assert "pandas" in extras["zoo"].split()  # rl_zoo3 writes its -optimize report with pandas
    assert {"tqdm", "rich"} <= set(extras["progress"].split())
    assert {"onnx", "onnxruntime"} <= set(extras["export"].split())


# ----------------------------------------------------------------------------- the packaged zoo configs
def test_the_default_config_folder_is_the_repositorys_in_a_source_install():
    assert default_config_dir() == ROOT / "zoo_configs"  # the editable install maps it; a wheel holds a copy
    assert "rkhs/Toy-v0" in yaml.safe_load((default_config_dir() / "rkhs_ac.yml").read_text())


@pytest.mark.parametrize(
    ("args", "added"),
    [
        (["--algo", "rkhs_ac", "--env", "rkhs/Toy-v0"], "rkhs_ac"),
        (["--algo=rkhs_ac", "-n", "-1"], "rkhs_ac"),
        (["--algo", "rkhs_ac", "-conf", "mine.yml"], None),
        (["--algo", "rkhs_ac", "--conf-file=mine.yml"], None),
        (["--algo", "ppo", "--env", "Pendulum-v1"], None),  # rl_zoo3's own YAML
        (["--env", "CartPole-v1"], None),  # rl_zoo3's default algo, ppo
        (["--algo"], None),  # malformed: left to rl_zoo3's parser
    ],
)
def test_train_gets_the_packaged_yaml_only_without_a_conf_flag(args, added):
    expected = args if added is None else [*args, "-conf", str(default_config_dir() / f"{added}.yml")]
    assert with_default_config(args) == expected


def test_train_without_a_packaged_yaml_is_left_to_rl_zoo3(monkeypatch, tmp_path):
    monkeypatch.setattr("sb3_rkhs.zoo.default_config_dir", lambda: tmp_path)  # a folder with no rkhs_ac.yml
    assert with_default_config(["--algo", "rkhs_ac"]) == ["--algo", "rkhs_ac"]


def test_zoo_train_without_conf_from_another_directory(tmp_path):
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "sb3_rkhs.zoo",
            "train",
            "--algo",
            "rkhs_ac",
            "--env",
            "rkhs/Toy-v0",
            "-n",
            "200",
            "--seed",
            "1",
            "--eval-freq",
            "-1",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    run_dir = tmp_path / "logs" / "rkhs_ac" / "rkhs-Toy-v0_1"
    model = sb3_rkhs.RKHSActorCritic.load(run_dir / "rkhs-Toy-v0.zip")
    # the Toy entry of the packaged YAML: the defaults, whose "auto" batch is the whole 200-step budget
    assert model.num_timesteps == 200 and model._n_iterations == 1
    saved_args = dict(yaml.unsafe_load((run_dir / "rkhs-Toy-v0" / "args.yml").read_text()))
    assert saved_args["conf_file"] == str(default_config_dir() / "rkhs_ac.yml")


# ----------------------------------------------------------------------------- without the [zoo] extra
def test_zoo_without_rl_zoo3_names_the_extra(tmp_path):
    result = run_python(
        """
        import runpy, sys
        sys.modules["rl_zoo3"] = None  # as if rl_zoo3 were not installed
        sys.argv = ["sb3_rkhs.zoo", "train", "--algo", "rkhs_ac"]
        runpy.run_module("sb3_rkhs.zoo", run_name="__main__")
        """,
        cwd=tmp_path,
    )
    assert result.returncode == 1
    assert result.stderr.strip() == (
        "error: python -m sb3_rkhs.zoo needs rl_zoo3, which is not installed: pip install 'sb3-rkhs[zoo]'"
    )


def test_experiments_without_rl_zoo3_names_the_extra(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "rl_zoo3", None)
    with pytest.raises(SystemExit) as exit_info:
        experiments_main.main(["paper", "--envs", "toy", "--seeds", "1", "--results", str(tmp_path)])
    assert exit_info.value.code == 2
    assert "paper needs rl_zoo3, which is not installed: pip install 'sb3-rkhs[zoo]'" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


# ----------------------------------------------------------------------------- the wheel
def test_the_wheel_holds_envs_configs_license_and_py_typed_and_runs_from_them(tmp_path):
    """Build the wheel from the tracked files, install it into a folder and import it from there."""
    source = tmp_path / "source"
    shutil.copytree(
        ROOT,
        source,
        ignore=shutil.ignore_patterns(
            ".git",
            ".venv",
            "build",
            "dist",
            "*.egg-info",
            "__pycache__",
            ".pytest_cache",
            ".hypothesis",
            "results",
            "runs",
            "logs",
        ),
    )
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "--no-input"]
    build = subprocess.run(
        [*pip, "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-w", str(tmp_path / "dist"), str(source)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert build.returncode == 0, build.stderr[-3000:]
    (wheel,) = (tmp_path / "dist").glob("sb3_rkhs-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert {name.split("/")[0] for name in names} == {"sb3_rkhs", wheel.name.split("-py3")[0] + ".dist-info"}
    configs = sorted((ROOT / "zoo_configs").rglob("*.yml"))
    assert configs
    for config in configs:
        assert f"sb3_rkhs/zoo_configs/{config.relative_to(ROOT / 'zoo_configs').as_posix()}" in names
    for module in (ROOT / "envs").glob("*.py"):
        assert f"sb3_rkhs/envs/{module.name}" in names
    assert "sb3_rkhs/py.typed" in names
    assert any(name.endswith(".dist-info/licenses/LICENSE") for name in names)

    site = tmp_path / "site"
    install = subprocess.run(
        [*pip, "install", "--no-deps", "--no-index", "--target", str(site), str(wheel)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert install.returncode == 0, install.stderr[-3000:]
    assert sorted(path.name for path in site.iterdir() if not path.name.endswith(".dist-info")) == ["sb3_rkhs"]
    user = tmp_path / "user"
    user.mkdir()
    result = run_python(
        f"""
        import importlib.util
        import gymnasium as gym
        import sb3_rkhs
        from sb3_rkhs.experiments.configs import default_config_dir
        from sb3_rkhs.zoo import with_default_config

        site = {str(site)!r}
        assert sb3_rkhs.__file__.startswith(site), sb3_rkhs.__file__
        assert sb3_rkhs.envs.__file__ == site + "/sb3_rkhs/envs/__init__.py", sb3_rkhs.envs.__file__
        gym.make("rkhs/Toy-v0").reset(seed=0)
        assert str(default_config_dir()) == site + "/sb3_rkhs/zoo_configs", default_config_dir()
        assert with_default_config(["--algo", "rkhs_ac"])[-1] == site + "/sb3_rkhs/zoo_configs/rkhs_ac.yml"
        assert importlib.util.find_spec("envs") is None
        print("ok")
        """,
        cwd=user,
        env={**os.environ, "PYTHONPATH": str(site)},
    )
    assert result.returncode == 0 and result.stdout.strip() == "ok", result.stderr[-3000:]
