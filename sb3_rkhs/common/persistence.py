"""Save and load of the kernel learners: clear errors for files that do not fit, and the learners'
parts (rebuilt from the hyperparameters on load) left out of the saved data."""

import io
import pathlib
import pickle
import zipfile
import zlib
from typing import Any, TypeVar

import torch as th
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.save_util import load_from_zip_file
from stable_baselines3.common.type_aliases import GymEnv

from sb3_rkhs.common.policies import PolicyStateError

SelfClearLoadErrors = TypeVar("SelfClearLoadErrors", bound="ClearLoadErrors")

#: the attributes that hold a learner's parts: built from the hyperparameters by ``_build_parts``
PARTS = ("_collector", "_estimator", "_step_rule", "_exploration")


class ClearLoadErrors(BaseAlgorithm):
    """SB3's ``load``, with a ValueError that says what is wrong with a file that does not fit."""

    @classmethod
    def load(
        cls: type[SelfClearLoadErrors],
        path: str | pathlib.Path | io.BufferedIOBase,
        env: GymEnv | None = None,
        device: th.device | str = "auto",
        custom_objects: dict[str, Any] | None = None,
        print_system_info: bool = False,
        force_reset: bool = True,
        **kwargs: Any,
    ) -> SelfClearLoadErrors:
        """Load a model saved by this algorithm (see ``BaseAlgorithm.load``).

        A file that is truncated, corrupt or saved by another algorithm raises a ValueError that
        says so. The policy's tensors are read with ``weights_only=True``; SB3's ``data`` section is
        cloudpickled, so only load files from trusted sources.

        :param path: path or file-like of the saved zip
        :param env: env to attach (None: predict only)
        :param device: unused by the numerics (kept for API parity)
        :param custom_objects: objects replacing saved ones on load, as in SB3
        :param print_system_info: print the saved and current system info
        :param force_reset: reset the env before the next learn()
        :param kwargs: attributes to override on the loaded model
        """
        try:
            return super().load(
                path,
                env=env,
                device=device,
                custom_objects=custom_objects,
                print_system_info=print_system_info,
                force_reset=force_reset,
                **kwargs,
            )
        except PolicyStateError as exc:
            raise ValueError(f"the policy arrays saved in {path!r} do not fit {cls.__name__}'s policy: {exc}") from exc
        except (
            zipfile.BadZipFile,
            EOFError,
            zlib.error,
            pickle.UnpicklingError,
            RuntimeError,
            KeyError,
            AssertionError,
            TypeError,
        ) as exc:
            raise ValueError(
                f"could not load a {cls.__name__} model from {path!r}: the file is truncated, corrupt or was not "
                f"saved by {cls.__name__} ({type(exc).__name__}: {exc})"
            ) from exc


class KernelPersistence(ClearLoadErrors):
    """SB3's save and load for an algorithm whose policy is a numpy object with a torch state dict."""

    policy: Any

    def _excluded_save_params(self) -> list[str]:
        """SB3's exclusions and the learner's parts (rebuilt from its hyperparameters on load)."""
        return [*super()._excluded_save_params(), *PARTS]

    def set_parameters(
        self,
        load_path_or_dict: str | dict[str, Any],
        exact_match: bool = True,
        device: th.device | str = "auto",
    ) -> None:
        """Load the policy's arrays from a saved zip or a ``{"policy": state_dict}`` mapping.

        Unlike SB3's default, a mismatch is reported as such, not as ``KeyError: 'policy.optimizer'``.

        :param load_path_or_dict: a path or file-like of a saved model, or a parameter mapping
        :param exact_match: require exactly the policy's keys
        :param device: unused (the arrays live on the CPU as numpy)
        """
        if isinstance(load_path_or_dict, dict):
            params = load_path_or_dict
        else:
            _, params, _ = load_from_zip_file(load_path_or_dict, device="cpu", load_data=False)
        if params is None or set(params) != {"policy"}:
            found = sorted(params) if params else []
            raise PolicyStateError(
                f"{type(self).__name__} expects saved parameters ['policy'], the file holds {found}; "
                "was it saved by another algorithm?"
            )
        self.policy.load_state_dict(params["policy"], strict=exact_match)
