"""The measured-curve comments written into the config YAMLs (sb3_rkhs.experiments.comments)."""

import json
from pathlib import Path

import yaml

from sb3_rkhs.experiments import comments as config_curves


def _run(folder: Path, seed: int, values: list[float]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    spec = {"eval_episodes": 7, "eval_every": 1000}
    (folder / f"seed_{seed}.json").write_text(json.dumps({"state": "done", "seed": seed, "spec": spec}))
    rows = ["algo,env,seed,budget,steps,iteration,seconds,return_undiscounted,return_discounted"]
    rows += [f"a,rkhs/Toy-v0,{seed},,{1000 * i},{i},0.0,{v},{v / 2}" for i, v in enumerate(values)]
    (folder / f"seed_{seed}.csv").write_text("\n".join(rows) + "\n")


def test_blocks_quote_the_runs_and_replace_the_previous_block(tmp_path):
    folder = tmp_path / "results" / "toy" / "para"
    _run(folder, 0, [1.0, 5.0, 10.0])
    _run(folder, 1, [2.0, 7.0, 14.0])
    (folder / "seed_2.json").write_text(json.dumps({"state": "failed", "seed": 2, "spec": {}}))  # ignored
    runs = config_curves.read_runs(folder)
    block = config_curves.comment("rkhs/Toy-v0", runs, "here")
    text = " ".join(line[2:] for line in block.splitlines())
    assert all(line.startswith("# ") and len(line) <= 100 for line in block.splitlines())
    assert "seeds 0, 1; 2k env steps" in text and "7 episodes every 1k steps" in text
    assert "final returns 10.00, 14.00 (mean 12.00, median 12.00 = 71% of the DP optimum 16.9; discounted 6.00)" in text
    assert "Median curve: 6.0 at 1k, 12.0 at 2k." in text

    config = tmp_path / "para.yml"
    config.write_text(
        "# header\n\n# hand-written note\nrkhs/Toy-v0:\n  n_episodes: 10\n\nrkhs/Other-v0:\n  n_episodes: 3\n"
    )
    before = yaml.safe_load(config.read_text())
    config_curves.write_blocks(config, {"rkhs/Toy-v0": block})
    first = config.read_text()
    assert first.index("# hand-written note") < first.index("# rkhs/Toy-v0 measured") < first.index("rkhs/Toy-v0:\n")
    _run(folder, 1, [2.0, 7.0, 20.0])
    config_curves.write_blocks(
        config, {"rkhs/Toy-v0": config_curves.comment("rkhs/Toy-v0", config_curves.read_runs(folder), "here")}
    )
    second = config.read_text()
    assert second.count("measured") == 1 and "20.00" in second and "14.00" not in second
    assert "# header" in second and "# hand-written note" in second
    assert yaml.safe_load(second) == before


def test_curve_comments_read_the_labelled_runs_and_write_the_set_file(tmp_path):
    _run(tmp_path / "results" / "toy" / "para-paper", 0, [1.0, 16.0])
    config = tmp_path / "para.yml"
    config.write_text("rkhs/Toy-v0:\n  n_episodes: 10\n")
    text = config_curves.curve_comments(
        tmp_path / "results", config, "para-paper", ["rkhs/Toy-v0", "rkhs/MountainCar-v0"], write=True
    )
    assert "final returns 16.00" in text and "rkhs/MountainCar-v0 measured: no finished run" in text
    assert config.read_text().startswith("# rkhs/Toy-v0 measured")
