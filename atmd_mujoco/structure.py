"""Mass, damping and stiffness of the shear building with its dampers; modal analysis. Pure numpy, no MuJoCo.

Degrees of freedom: x = [x_1 ... x_n, x_d1 ...], displacements relative to the ground, floor 1 first, then the
dampers in the description's order. The equation of motion is  M x'' + C x' + K x = -M L xg'' + D u  with L a
vector of ones and D the actuator's influence: -1 on the active damper's floor, +1 on the active damper (the
actuator pushes its mass and pulls the floor it stands on).

The functions take the structural description (atmd_mujoco/spec.py) by duck type: this module imports no other
of the package's, so every module may import it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg


def story_stiffness_matrix(k) -> np.ndarray:
    """Tridiagonal matrix of a shear building: story i (value k_i) joins floor i-1 (the ground for i = 1) and i.
    Used for the stiffnesses and for the stories' dashpots."""
    k = np.asarray(k, dtype=float)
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
    D: np.ndarray  # actuator influence (zeros without the dampers)
    L: np.ndarray  # ground influence, ones
    with_tmd: bool

    @property
    def n_dof(self) -> int:
        return self.M.shape[0]


@dataclass(frozen=True)
class PlantProperties:
    """Per element, what the model of the plant `spec.perturbed(plant)` is built of (mjcf.py)."""
    floor_mass_kg: np.ndarray
    story_stiffness_N_per_m: np.ndarray
    floor_damping_Ns_per_m: np.ndarray   # floor i to the ground: (1 + dC) a0 m_i (nominal m)
    story_damping_Ns_per_m: np.ndarray   # across story i: (1 + dC) a1 k_i (nominal k)
    story_geometric_stiffness_N_per_m: np.ndarray  # P_i / h_i with P-Delta (geometric_stiffness), else zeros


def plant_properties(spec, plant=None) -> PlantProperties:
    """m = (1 + dM) m, k = (1 + dK) k, and Rayleigh's dashpots of the nominal building times (1 + dC): the damping
    follows dC alone, not dM or dK (the plant's factors: spec.perturbed)."""
    spec = spec.perturbed(plant)
    dM, dK, dC = spec.plant_factors
    m, k = np.asarray(spec.floor_mass_kg, dtype=float), np.asarray(spec.story_stiffness_N_per_m, dtype=float)
    return PlantProperties((1 + dM) * m, (1 + dK) * _by_story(spec, k), (1 + dC) * spec.rayleigh_a0 * m,
                           (1 + dC) * spec.rayleigh_a1 * k, geometric_stiffness(spec, plant))


def geometric_stiffness(spec, plant=None) -> np.ndarray:
    """P-Delta of a shear building, linearised: story i carries the gravity load above it, P_i = g (sum_{j >= i}
    m_j + the dampers' masses on floors >= i), and its drift x_i tilts that load by x_i / h_i, a shear P_i x_i / h_i
    that pushes the drift on: a story spring of stiffness -P_i / h_i. Zeros unless the description has p_delta.
    The plant's masses (1 + dM) m_j; the dampers' as designed."""
    spec = spec.perturbed(plant)
    n = spec.n_floors
    if not spec.p_delta:
        return np.zeros(n)
    m = (1 + spec.plant_factors[0]) * np.asarray(spec.floor_mass_kg, dtype=float)
    for d in spec.dampers:
        m[d.floor - 1] += d.mass_kg
    above = np.cumsum(m[::-1])[::-1]
    return spec.gravity_mps2 * above / np.asarray(spec.story_height_m, dtype=float)


def _by_story(spec, k: np.ndarray) -> np.ndarray:
    """k_i (1 + story_dK_i), or k itself when the plant has no story factors (so its numbers stay to the bit)."""
    story = spec.plant_story_dK
    return k * (1.0 + np.asarray(story, dtype=float)) if len(story) else k


def structural_matrices(spec, plant=None, with_tmd: bool = True) -> StructuralMatrices:
    """M, C, K of the plant `spec.perturbed(plant)`: M = (1 + dM) M_b, K = (1 + dK) K_b (the stories' k_i times
    1 + story_dK_i when the plant has them) - K_g (P-Delta, with the description's p_delta: story springs of
    -P_i / h_i, geometric_stiffness), C = (1 + dC)(a0 M_b + a1 K_b) of the nominal building (Rayleigh: the
    mass-proportional part acts between each floor and the ground, diagonal in relative coordinates), and,
    with_tmd, every damper tied to its floor."""
    spec = spec.perturbed(plant)
    dM, dK, dC = spec.plant_factors
    M_b = np.diag(np.asarray(spec.floor_mass_kg, dtype=float))
    k = np.asarray(spec.story_stiffness_N_per_m, dtype=float)
    K_b = story_stiffness_matrix(_by_story(spec, k))
    C_b = spec.rayleigh_a0 * M_b + spec.rayleigh_a1 * story_stiffness_matrix(k)  # the nominal building's damping
    M_b, K_b, C_b = (1 + dM) * M_b, (1 + dK) * K_b, (1 + dC) * C_b
    if spec.p_delta:  # the damping stays on the initial stiffness
        K_b = K_b - story_stiffness_matrix(geometric_stiffness(spec))
    n = spec.n_floors
    if not with_tmd:
        return StructuralMatrices(M_b, C_b, K_b, np.zeros(n), np.ones(n), False)
    nd = n + len(spec.dampers)
    M, K, C = (np.zeros((nd, nd)) for _ in range(3))
    M[:n, :n], K[:n, :n], C[:n, :n] = M_b, K_b, C_b
    D = np.zeros(nd)
    for j, d in enumerate(spec.dampers):
        f, i = d.floor - 1, n + j
        M[i, i] = d.mass_kg
        for mat, val in ((K, d.stiffness_N_per_m), (C, d.damping_Ns_per_m)):
            mat[f, f] += val
            mat[i, i] += val
            mat[f, i] -= val
            mat[i, f] -= val
        if d.active:
            D[f], D[i] = -1.0, 1.0
    return StructuralMatrices(M, C, K, D, np.ones(nd), True)


@dataclass(frozen=True)
class ModalResult:
    frequencies_rad_s: np.ndarray
    periods_s: np.ndarray
    damping_ratios: np.ndarray  # modal damping phi^T C phi / (2 w phi^T M phi), exact for Rayleigh damping
    mode_shapes: np.ndarray  # columns, mass-normalised


def mode_shapes(M: np.ndarray, K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """w^2 ascending and the mass-normalised mode shapes (columns) of K phi = w^2 M phi."""
    return scipy.linalg.eigh(K, M)


def modal_analysis(mats: StructuralMatrices) -> ModalResult:
    """Undamped modes of (M, K) and the damping ratio each mode sees (an active mass driver's zero-frequency mode
    has ratio inf)."""
    w2, phi = mode_shapes(mats.M, mats.K)
    w = np.sqrt(np.maximum(w2, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        zeta = np.einsum("ij,jk,ki->i", phi.T, mats.C, phi) / (2 * w)
        return ModalResult(w, 2 * np.pi / w, zeta, phi)


def yield_drifts_base_shear(masses, stiffness, heights, weight_N: float, c_y: float) -> np.ndarray:
    """x_y,i = V_y,i / k_i,  V_y,i = C_y W sum_{j >= i} m_j h_j / sum_j m_j h_j: the story shears of a lateral
    force C_y W distributed over the height in proportion to m_j h_j (the equivalent lateral force method's
    inverted triangle)."""
    mh = np.asarray(masses) * np.asarray(heights)
    share = np.cumsum(mh[::-1])[::-1] / mh.sum()
    return c_y * weight_N * share / np.asarray(stiffness)
