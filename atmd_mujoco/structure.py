"""Mass, damping and stiffness of the shear building with its TMD; modal analysis. Pure numpy, no MuJoCo.

Degrees of freedom: x = [x_1 ... x_n, x_TMD], displacements relative to the ground, floor 1 first. The equation
of motion is  M x'' + C x' + K x = -M L xg'' + D u  with L a vector of ones and D = [0, ..., 0, -1, +1]^T (the
actuator pushes the TMD and pulls the roof).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .spec import BuildingSpec, Plant


def story_stiffness_matrix(k: np.ndarray) -> np.ndarray:
    """Tridiagonal K of a shear building: story i (stiffness k_i) joins floor i-1 (the ground for i = 1) and i."""
    n = len(k)
    K = np.zeros((n, n))
    for i in range(n):
        K[i, i] += k[i]
        if i > 0:
            K[i - 1, i - 1] += k[i]
            K[i - 1, i] -= k[i]
            K[i, i - 1] -= k[i]
    return K


def natural_frequencies(M: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Undamped circular frequencies w (rad/s), ascending, from K phi = w^2 M phi."""
    return np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True))


def rayleigh_coefficients(xi: float, w_i: float, w_j: float) -> tuple[float, float]:
    """a0 = 2 xi w_i w_j / (w_i + w_j), a1 = 2 xi / (w_i + w_j): ratio xi in the modes at w_i and w_j."""
    return 2 * xi * w_i * w_j / (w_i + w_j), 2 * xi / (w_i + w_j)


@dataclass(frozen=True)
class StructuralMatrices:
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    D: np.ndarray  # actuator influence (zeros without a TMD)
    L: np.ndarray  # ground influence, ones
    with_tmd: bool

    @property
    def n_dof(self) -> int:
        return self.M.shape[0]


def structural_matrices(spec: BuildingSpec, plant: Plant = Plant(), with_tmd: bool = True) -> StructuralMatrices:
    """M, C, K of the plant: the building scaled by (1 + dM), (1 + dK), (1 + dC), the TMD as designed.

    Building damping is Rayleigh, C_b = a0 M_b + a1 K_b with a0, a1 of the nominal building; its mass-proportional
    part acts between each floor and the ground (it is diagonal in relative coordinates).
    """
    m = np.asarray(spec.floor_mass_kg)
    M_b = np.diag(m)
    K_b = story_stiffness_matrix(np.asarray(spec.story_stiffness_N_per_m))
    C_b = spec.rayleigh_a0 * M_b + spec.rayleigh_a1 * K_b
    M_b, K_b, C_b = (1 + plant.dM) * M_b, (1 + plant.dK) * K_b, (1 + plant.dC) * C_b
    n = spec.n_floors
    if not with_tmd:
        return StructuralMatrices(M_b, C_b, K_b, np.zeros(n), np.ones(n), False)
    t = spec.tmd
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = M_b
    M[n, n] = t.mass_kg
    K = np.zeros_like(M)
    K[:n, :n] = K_b
    C = np.zeros_like(M)
    C[:n, :n] = C_b
    for mat, val in ((K, t.stiffness_N_per_m), (C, t.damping_Ns_per_m)):
        mat[n - 1, n - 1] += val
        mat[n, n] += val
        mat[n - 1, n] -= val
        mat[n, n - 1] -= val
    D = np.zeros(n + 1)
    D[n - 1], D[n] = -1.0, 1.0
    return StructuralMatrices(M, C, K, D, np.ones(n + 1), True)


@dataclass(frozen=True)
class ModalResult:
    frequencies_rad_s: np.ndarray
    periods_s: np.ndarray
    damping_ratios: np.ndarray  # modal damping phi^T C phi / (2 w phi^T M phi), exact for Rayleigh damping
    mode_shapes: np.ndarray  # columns, mass-normalised


def modal_analysis(mats: StructuralMatrices) -> ModalResult:
    """Undamped modes of (M, K) and the damping ratio each mode sees."""
    w2, phi = scipy.linalg.eigh(mats.K, mats.M)
    w = np.sqrt(w2)
    zeta = np.einsum("ij,jk,ki->i", phi.T, mats.C, phi) / (2 * w)
    return ModalResult(w, 2 * np.pi / w, zeta, phi)
