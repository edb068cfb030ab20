"""Behaviour cloning: an MLP policy fitted to demonstrations (scikit-learn, CPU, seconds).

The policy maps a ``SemsafeEnv`` observation to a twist action (6,) in [-1, 1] through

    x = [p_held (3), p_place - p_held (3), r_x (3), r_z (3)]     (r_x, r_z: TCP x and z axes)

standardised with the demonstrations' mean and deviation, and a multilayer perceptron
(``HIDDEN`` tanh units, Adam on the squared error, ``MAX_EPOCHS`` passes). It sees neither
the scene's objects nor any barrier: what it learns of where to go comes from the demos alone.
Fitting is deterministic for a seed (``random_state``, one BLAS thread).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from semsafe.exceptions import InvalidInputError
from semsafe.gym.env import HELD, PLACE, QUAT

try:
    from sklearn.exceptions import ConvergenceWarning
    from sklearn.neural_network import MLPRegressor
    from threadpoolctl import threadpool_limits
except ImportError as exc:  # pragma: no cover - the extra is in the test install
    raise ImportError("behaviour cloning needs scikit-learn: pip install 'semsafe[learn]'") from exc

HIDDEN = (64, 64)
MAX_EPOCHS = 200


def policy_features(observations: np.ndarray) -> np.ndarray:
    """The policy's inputs x (N, 12) of observations (N, D) (module doc)."""
    obs = np.atleast_2d(np.asarray(observations, float))
    axes = Rotation.from_quat(obs[:, QUAT]).as_matrix()
    return np.hstack([obs[:, HELD], obs[:, PLACE] - obs[:, HELD], axes[:, :, 0], axes[:, :, 2]])


@dataclass
class ClonedPolicy:
    """A fitted policy: ``policy(obs)`` is the twist action (6,) for one observation."""

    mean: np.ndarray
    scale: np.ndarray
    model: MLPRegressor

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        x = (policy_features(observation) - self.mean) / self.scale
        return np.clip(self.model.predict(x)[0], -1.0, 1.0)


def fit_policy(observations: np.ndarray, actions: np.ndarray, seed: int = 0) -> ClonedPolicy:
    """Fit the MLP to demonstrations: observations (N, D), actions (N, 6)."""
    obs, act = np.asarray(observations, float), np.asarray(actions, float)
    if obs.ndim != 2 or act.shape != (len(obs), 6) or len(obs) < 10:
        raise InvalidInputError(
            f"need N >= 10 observations (N, D) and actions (N, 6), got {obs.shape} and {act.shape}"
        )
    if not (np.all(np.isfinite(obs)) and np.all(np.isfinite(act))):
        raise InvalidInputError("demonstrations must be finite")
    x = policy_features(obs)
    mean, scale = x.mean(axis=0), np.maximum(x.std(axis=0), 1e-6)
    model = MLPRegressor(
        hidden_layer_sizes=HIDDEN,
        activation="tanh",
        solver="adam",
        learning_rate_init=1e-3,
        batch_size=256,
        max_iter=MAX_EPOCHS,
        tol=1e-6,
        n_iter_no_change=20,
        random_state=seed,
    )
    with warnings.catch_warnings(), threadpool_limits(1):
        warnings.simplefilter("ignore", ConvergenceWarning)  # the epoch budget is fixed on purpose
        model.fit((x - mean) / scale, act)
    return ClonedPolicy(mean, scale, model)
